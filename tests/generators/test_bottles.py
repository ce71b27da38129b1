"""Bottles: preset numbers, splits, rows, preview, and the filling's effect on the label."""

from __future__ import annotations

import numpy as np
import pytest

from generators.datasets.bottles import Bottles, BottlesConfig
from tests.generators.test_letters import check_preview, check_rows, make_tiny


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    config = BottlesConfig.preset("tiny")
    return (config, *make_tiny(Bottles(), config, tmp_path_factory, "bottles"))


def test_paper_preset_has_the_thesis_numbers():
    config = BottlesConfig.preset("paper")
    assert config.test_categories == ("bottle_2", "bottle_6") and len(config.train_categories) == 6
    assert sum(len(v) for v in Bottles().splits(config).values()) == 8 * 84
    assert sum(s.num_rows for s in Bottles().plan(config)) == 8 * 84 * 30


def test_rows_splits_and_preview(made, tmp_path):
    config, ds, out = made
    check_rows(ds, config)
    check_preview(out, tmp_path)


def test_mujoco_trials_repeat_exactly_and_hold_a_bottle_at_its_centre_of_mass():
    from generators.physics.bottles import make_bottle
    from generators.physics.grasping import Grasp
    from generators.physics.mujoco_gripper import BottleSim

    bottle = make_bottle("bottle_1", 0, homogeneous=True)
    sim = BottleSim(bottle)
    com = bottle.com
    g = Grasp.from_world(sim.camera, np.array([com[0], 0.0, 0.5 * com[2]]), np.pi / 2, 0.06)
    first = sim.execute(g)
    sim.execute(Grasp.from_world(sim.camera, np.array([0.08, 0.0, 0.02]), 1.0, 0.06))
    assert sim.execute(g) == first
    assert first.success and first.lift_height > 0.08
