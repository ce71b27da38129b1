"""Chairs: the paper numbers, masks against a re-rendering of every view, camera poses, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from generators.datasets import chairs
from generators.datasets.chairs import Chairs, ChairsConfig
from generators.errors import UsageError


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    from generators.dataset import open_dataset
    from generators.framework import make_dataset

    config = ChairsConfig.preset("tiny")
    out = tmp_path_factory.mktemp("chairs") / "ds"
    make_dataset(Chairs(), config, str(out), preset="tiny", workers=1)
    return config, open_dataset(out), out


def test_paper_preset_has_the_thesis_numbers():
    config = ChairsConfig.preset("paper")
    assert (config.train_scenes, config.val_scenes, config.eval_scenes, config.views) == (5_000, 125, 500, 4)
    assert (config.chair_shapes, config.floor_textures, chairs.CHAIRS) == (1_200, 50, 4)
    assert config.renderer == "cycles"
    rows = {}
    for spec in Chairs().plan(config):
        rows[spec.split] = rows.get(spec.split, 0) + spec.num_rows
    assert rows == {"train": 20_000, "val_ic": 500, "test_ic": 2_000}
    # object discovery: the first 2,500 training and 125 test scenes are 10,000 and 500 images
    assert 2_500 * config.views == 10_000 and 125 * config.views == 500


@pytest.mark.parametrize("override", [{"chair_shapes": 3}, {"floor_textures": 0}, {"views": 0},
                                      {"train_scenes": 0, "val_scenes": 0, "eval_scenes": 0},
                                      {"val_scenes": -1}, {"min_visible_pixels": 0},
                                      {"renderer": "povray"}, {"samples": 0}, {"asset_seed": -1},
                                      {"scenes_per_shard": 0}])
def test_bad_configs_are_usage_errors(override):
    with pytest.raises(UsageError):
        ChairsConfig.preset("tiny", **override)


def _placed(row: dict, config: ChairsConfig) -> list[chairs.Placed]:
    return [chairs.Placed(int(i), r, p[:2], chairs.chair(int(i), config.asset_seed))
            for i, r, p in zip(row["object"], row["rotation"], row["position"], strict=True)]


def test_masks_partition_every_view_and_agree_with_the_rendered_instances(made):
    from generators.render.raster import render
    from generators.scene import Camera, rigid

    config, ds, _ = made
    assert ds.splits == ["train", "val_ic", "test_ic"]
    sizes = (config.train_scenes, config.val_scenes, config.eval_scenes)
    assert [ds.num_rows(s) for s in ds.splits] == [n * config.views for n in sizes]
    for split in ds.splits:
        for row in ds.iter_rows(split):
            labels = row["mask"]
            assert labels.dtype == np.uint8 and labels.shape == (128, 128) and row["num_objects"] == 4
            pixels = np.bincount(labels.ravel(), minlength=5)
            assert len(pixels) == 5 and pixels[0] > 0
            assert pixels[1:].min() >= config.min_visible_pixels
            cam = Camera(row["K"], 128, 128, rigid(row["camera_R"], row["camera_t"]))
            placed = _placed(row, config)
            np.testing.assert_allclose([c.position for c in placed], row["position"])
            frame = render(chairs.scene_of(placed, chairs.floor(row["floor"], config.asset_seed), cam))
            np.testing.assert_array_equal(frame.instance, labels)


def test_views_of_a_scene_share_the_chairs_and_circle_it(made):
    config, ds, _ = made
    rows = list(ds.iter_rows("train"))
    by_scene: dict[int, list[dict]] = {}
    for row in rows:
        by_scene.setdefault(row["scene"], []).append(row)
    assert sorted(by_scene) == list(range(config.train_scenes))
    for views in by_scene.values():
        assert [v["view"] for v in views] == list(range(config.views))
        first = views[0]
        assert len(set(first["object"])) == 4 and (first["object"] < config.chair_shapes).all()
        assert 0 <= first["floor"] < config.floor_textures
        for v in views:
            for name in ("object", "position", "rotation", "floor"):
                np.testing.assert_array_equal(v[name], first[name])
            R, t = v["camera_R"], v["camera_t"]
            eye = -R.T @ t
            assert np.linalg.norm(eye - chairs.TARGET) == pytest.approx(chairs.DISTANCE)
            low, high = np.radians(chairs.ELEVATION_DEG)
            assert low <= v["elevation"] <= high
            expected = chairs.camera(v["azimuth"], v["elevation"])  # the pose is the view's angles
            np.testing.assert_allclose(R, expected.world_to_camera[:3, :3], atol=1e-12)
            np.testing.assert_allclose(t, expected.world_to_camera[:3, 3], atol=1e-12)
            np.testing.assert_array_equal(v["K"], expected.K)
        azimuths = np.sort([v["azimuth"] for v in views])
        np.testing.assert_allclose(np.diff(azimuths), 2 * np.pi / config.views, atol=1e-9)
        # apart on the floor
        placed = _placed(first, config)
        for i, a in enumerate(placed):
            for b in placed[i + 1:]:
                assert np.linalg.norm(a.xy - b.xy) >= a.radius + b.radius + chairs.GAP


@pytest.mark.slow  # a process pool
def test_same_seed_same_fingerprint_with_two_workers(made, tmp_path):
    from generators.framework import make_dataset

    config, ds, _ = made
    result = make_dataset(Chairs(), config, str(tmp_path / "ds"), preset="tiny", workers=2)
    assert result.card.fingerprint == ds.card.fingerprint


def test_preview_shows_image_beside_its_masks(made, tmp_path):
    from generators.cli import main

    _, ds, out = made
    row = ds.get("train", 1)
    assert Chairs().annotate(row["image"].copy(), row).shape == (128, 256, 3)
    assert Chairs().caption(row) == "#0 view 1"
    assert main(["preview", str(out), "--out", str(tmp_path / "sheet.png"), "--n", "4"]) == 0
