"""Grasp candidates, crops and the physics: the label must carry the mass distribution."""

from __future__ import annotations

import numpy as np
import pytest

from generators.physics.grasping import Grasp, OverheadCamera, crop, sample_grasps
from generators.physics.letters import letter_from_cells

SIZE = 0.025
CUBES = 8


def _bar(masses: list[float]):
    cells = [(i, 0) for i in range(len(masses))]
    n = len(masses)
    return letter_from_cells("bar", SIZE, cells, [0] * n, np.array(masses), np.full(n, 0.6))


def _successes(letter, xs: list[float]) -> int:
    """Grasps across the bar (which lies along world x) at the given x positions."""
    from generators.physics.pybullet_gripper import LetterSim

    sim = LetterSim(letter)
    try:
        cam = sim.camera
        return sum(sim.execute(Grasp.from_world(cam, np.array([x, 0.0, 0.3 * SIZE]), np.pi / 2, SIZE)).success
                   for x in xs)
    finally:
        sim.close()


def test_grasp_at_the_centre_of_mass_of_a_uniform_bar_succeeds_and_off_a_heavy_end_fails_more():
    uniform = _bar([0.03] * CUBES)
    heavy_far_end = _bar([0.03] * (CUBES - 1) + [0.5])
    jitter = [-0.004, -0.002, 0.0, 0.002, 0.004]
    com = uniform.com[0]
    assert _successes(uniform, [com + d for d in jitter]) == len(jitter)
    light_end = uniform.centres[1, 0]  # second cube from the light end
    at_light_end = _successes(heavy_far_end, [light_end + d for d in jitter])
    at_light_end_uniform = _successes(uniform, [light_end + d for d in jitter])
    assert at_light_end < at_light_end_uniform
    assert at_light_end <= 1


def test_trials_replay_exactly_in_a_fresh_simulator():
    from generators.physics.pybullet_gripper import LetterSim

    def run() -> list:
        sim = LetterSim(_bar([0.03] * 4 + [0.2] * 4))
        cam = sim.camera
        out = [sim.execute(Grasp.from_world(cam, np.array([x, 0.0, 0.008]), np.pi / 2, SIZE))
               for x in (0.01, -0.05)]
        sim.close()
        return out

    assert run() == run()


def _bar_depth(angle: float) -> tuple[np.ndarray, OverheadCamera]:
    """A synthetic depth image: a 3 cm tall, 2.5 cm wide bar through the centre at ``angle``."""
    cam = OverheadCamera()
    v, u = np.mgrid[:cam.size, :cam.size].astype(float) - (cam.size - 1) / 2
    across = -u * np.sin(angle) + v * np.cos(angle)
    depth = np.where(np.abs(across) < 6.0, cam.height - 0.03, cam.height).astype(np.float32)
    return depth, cam


@pytest.mark.parametrize("angle", [0.0, 0.7, 2.0])
def test_candidates_are_antipodal_across_the_bar(angle):
    depth, cam = _bar_depth(angle)
    grasps = sample_grasps(depth, cam, 20, np.random.default_rng(0))
    assert len(grasps) == 20
    normal = np.array([-np.sin(angle), np.cos(angle)])
    for g in grasps:
        axis = np.array([np.cos(g.angle), np.sin(g.angle)])
        # Inside the friction cone of the true normal, up to the pixel normals' error (a few degrees).
        assert abs(axis @ normal) >= np.cos(np.arctan(0.5) + np.radians(8))
        centre = np.array([g.u, g.v]) - (cam.size - 1) / 2
        assert abs(centre @ normal) < 3.0  # centred on the bar
        assert cam.height - 0.03 < g.depth < cam.height  # between the bar's top and the table
        assert 0.015 < g.width < 0.04


def test_crop_turns_the_grasp_axis_onto_the_rows():
    depth, cam = _bar_depth(0.7)
    g = sample_grasps(depth, cam, 1, np.random.default_rng(1))[0]
    window = crop(depth, g)
    assert window.shape == (32, 32) and window.dtype == np.float32
    # The bar runs across the grasp axis, so after turning it is a vertical band in the middle.
    columns = window.mean(0)
    assert columns[15:17].max() < cam.height - 0.015 and columns[[0, -1]].min() > cam.height - 0.005


def test_world_and_image_round_trip():
    cam = OverheadCamera()
    g = Grasp.from_world(cam, np.array([0.03, -0.05, 0.01]), 0.4, 0.03)
    np.testing.assert_allclose(g.position(cam), [0.03, -0.05, 0.01], atol=1e-12)
    assert g.yaw == pytest.approx(0.4)
    assert g.u > (cam.size - 1) / 2 and g.v > (cam.size - 1) / 2  # +x is right, -y is down
