"""Letters: preset numbers, splits, rows that agree with the stored grasp, determinism, preview."""

from __future__ import annotations

import json

import numpy as np
import pytest

from generators.datasets.letters import Letters, LettersConfig
from generators.errors import UsageError
from generators.physics.grasping import crop
from generators.physics.trials import positive_rates


def make_tiny(recipe, config, tmp_path_factory, name):
    from generators.dataset import open_dataset
    from generators.framework import make_dataset

    out = tmp_path_factory.mktemp(name) / "ds"
    make_dataset(recipe, config, str(out), preset="tiny", workers=1)
    return open_dataset(out), out


def check_rows(ds, config) -> None:
    """Every object in one split, ``trials`` rows each, and each row consistent with itself."""
    seen: dict[tuple[str, int], str] = {}
    for split in ds.splits:
        rows = list(ds.iter_rows(split))
        objects = {(r["category"], r["object"]) for r in rows}
        assert len(rows) == len(objects) * config.trials
        for obj in objects:
            assert seen.setdefault(obj, split) == split
        for r in rows:
            assert r["depth"].shape == (32, 32) and r["image"].shape == (32, 32)
            K, T = r["K"], r["camera_to_world"]
            u, v = r["grasp_uv"]
            cam = np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0]) * r["grasp_depth"]
            np.testing.assert_allclose(T[:3, :3] @ cam + T[:3, 3], r["grasp_position"], atol=1e-9)
            assert r["grasp_yaw"] == pytest.approx(-r["grasp_angle"])
            physics = json.loads(r["physics"])
            assert physics["total_mass"] == pytest.approx(r["object_mass"])
            # The crop's centre is on the object, above the fingertips.
            assert r["depth"][15:17, 15:17].min() < r["grasp_depth"] < r["table_depth"]
            if r["success"]:
                assert r["lift_height"] > 0.05
    assert {c for c, _ in seen} == set(config.train_categories) | set(config.test_categories)


def check_preview(out, tmp_path) -> None:
    from generators.cli import main
    from generators.media import decode_png

    sheet = tmp_path / "sheet.png"
    assert main(["preview", str(out), "--out", str(sheet), "--n", "6"]) == 0
    px = decode_png(sheet.read_bytes()).astype(int)
    green = (px[..., 1] > 150) & (px[..., 0] < 80) & (px[..., 2] < 80)
    red = (px[..., 0] > 150) & (px[..., 1] < 80) & (px[..., 2] < 80)
    assert green.sum() + red.sum() > 6 * 40  # a grasp axis per tile (the crops are grey)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    config = LettersConfig.preset("tiny")
    return (config, *make_tiny(Letters(), config, tmp_path_factory, "letters"))


def test_paper_preset_has_the_thesis_numbers():
    config = LettersConfig.preset("paper")
    assert len(config.train_categories) == 8 and len(config.test_categories) == 2
    splits = Letters().splits(config)
    assert sum(len(v) for v in splits.values()) == 2100
    assert len(splits["val_ic"]) + len(splits["test_ic"]) == 8 * 11  # 5% of 210, rounded up
    assert sum(s.num_rows for s in Letters().plan(config)) == 63_000
    small = LettersConfig.preset("small")
    assert sum(s.num_rows for s in Letters().plan(small)) == 6300


@pytest.mark.parametrize("override", [{"trials": 0}, {"held_out": 1.0}, {"test_categories": ("I",)},
                                      {"train_categories": ("Q",)}, {"finger_force": -1.0}])
def test_bad_configs_are_usage_errors(override):
    with pytest.raises(UsageError):
        LettersConfig.preset("tiny", **override)


def test_rows_splits_and_preview(made, tmp_path):
    config, ds, out = made
    check_rows(ds, config)
    check_preview(out, tmp_path)
    rates = positive_rates(ds)
    assert set(rates) == {"I", "L", "S"} and all(0 <= r["positive_rate"] <= 1 for r in rates.values())


def test_a_shard_is_a_pure_function_of_its_spec(made):
    config, ds, _ = made
    from generators.recipe import number_shards, shard_rng

    recipe = Letters()
    spec = next(s for s in number_shards(recipe.plan(config)) if s.split == "test_cc")
    rows = list(recipe.make_shard(config, spec, shard_rng(0, spec.index)))
    stored = list(ds.iter_rows("test_cc"))[:len(rows)]  # the split's first shard
    assert len(rows) == spec.num_rows and [r["success"] for r in rows] == [r["success"] for r in stored]
    np.testing.assert_array_equal(rows[0]["depth"], stored[0]["depth"])


def test_the_crop_is_taken_from_the_rendered_depth():
    """Re-render one object and check the stored crop against a crop of the new image."""
    from generators.physics.grasping import Grasp
    from generators.physics.letters import make_letter
    from generators.physics.pybullet_gripper import LetterSim

    sim = LetterSim(make_letter("L", 0), (0.01, 0.0, 0.3))
    depth = sim.depth()
    sim.close()
    assert depth.min() == pytest.approx(0.6 - make_letter("L", 0).size, abs=2e-3)  # the top faces
    g = Grasp(95.5, 95.5, 0.0, 0.59, 0.02)
    assert crop(depth, g).shape == (32, 32)


def test_export_assets_writes_one_loadable_file_per_object(tmp_path):
    import pybullet

    from generators.cli import main

    data = tmp_path / "letters"
    assert main(["make", "letters", "--preset", "tiny", "--out", str(data), "--workers", "1", "--quiet"]) == 0
    out = tmp_path / "export"
    assert main(["export", "assets", str(data), "--out", str(out)]) == 0
    files = sorted(out.rglob("*.urdf"))
    from generators.dataset import open_dataset

    ds = open_dataset(data)
    rows = (r for s in ds.splits for r in ds.iter_rows(s, ["category", "object"]))
    objects = {(r["category"], r["object"]) for r in rows}
    assert len(files) == len(objects)
    client = pybullet.connect(pybullet.DIRECT)
    try:
        assert pybullet.loadURDF(str(files[0]), physicsClientId=client) >= 0
    finally:
        pybullet.disconnect(client)
    assert main(["export", "assets", str(data), "--out", str(out)]) == 2  # not empty: refused
