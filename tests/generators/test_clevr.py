"""CLEVR: the paper numbers, masks against a re-rendering of the stored scene, attributes, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from generators.datasets import clevr
from generators.datasets.clevr import Clevr, ClevrConfig
from generators.errors import UsageError


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    from generators.dataset import open_dataset
    from generators.framework import make_dataset

    config = ClevrConfig.preset("tiny")
    out = tmp_path_factory.mktemp("clevr") / "ds"
    make_dataset(Clevr(), config, str(out), preset="tiny", workers=1)
    return config, open_dataset(out), out


@pytest.mark.parametrize(("max_objects", "train"), [(4, 5_000), (6, 10_000), (10, 0)])
def test_paper_presets_have_the_thesis_numbers(max_objects, train):
    config = ClevrConfig.preset("paper", max_objects=max_objects)
    val = 500 if train else 0  # model selection needs a training set
    assert (config.train_images, config.val_images, config.eval_images, config.renderer) == (
        train, val, 500, "cycles")
    rows = {}
    for spec in Clevr().plan(config):
        rows[spec.split] = rows.get(spec.split, 0) + spec.num_rows
    assert rows == ({"train": train, "val_ic": val} if train else {}) | {"test_ic": 500}
    assert Clevr().dirname(config, "paper") == f"clevr{max_objects}-paper"
    assert ClevrConfig.preset("paper", max_objects=max_objects, train_images=7).train_images == 7
    assert ClevrConfig.preset("small", max_objects=max_objects).renderer == "raster"


@pytest.mark.parametrize("override", [{"max_objects": 5}, {"renderer": "povray"}, {"min_visible_pixels": 0},
                                      {"min_visible_pixels": 10_000},
                                      {"train_images": 0, "val_images": 0, "eval_images": 0},
                                      {"eval_images": -1}, {"val_images": -1}, {"samples": 0},
                                      {"images_per_shard": 0}])
def test_bad_configs_are_usage_errors(override):
    with pytest.raises(UsageError):
        ClevrConfig.preset("tiny", **override)


def _things(row: dict) -> list[clevr.Thing]:
    return [clevr.Thing(clevr.SHAPES[row["shape"][k]], clevr.SIZES[row["size"][k]],
                        list(clevr.COLOURS)[row["colour"][k]], clevr.MATERIALS[row["material"][k]],
                        row["rotation"][k], row["position"][k][:2]) for k in range(row["num_objects"])]


def test_masks_partition_the_image_and_agree_with_the_rendered_instances(made):
    from generators.render.raster import render
    from generators.scene import Camera, rigid

    config, ds, _ = made
    assert ds.splits == ["train", "val_ic", "test_ic"]
    assert [ds.num_rows(s) for s in ds.splits] == [config.train_images, config.val_images, config.eval_images]
    for split in ds.splits:
        for row in ds.iter_rows(split):
            n, labels = row["num_objects"], row["mask"]
            assert labels.dtype == np.uint8 and labels.shape == (128, 128)
            assert row["image"].shape == (128, 128, 3)
            pixels = np.bincount(labels.ravel(), minlength=n + 1)
            assert len(pixels) == n + 1 and pixels[0] > 0  # labels 0 .. n only, background first
            assert pixels[1:].min() >= config.min_visible_pixels
            cam = Camera(row["K"], 128, 128, rigid(row["camera_R"], row["camera_t"]))
            things = _things(row)
            np.testing.assert_allclose([t.position for t in things], row["position"][:n])
            frame = render(clevr.scene_of(cam, [], things))
            np.testing.assert_array_equal(frame.instance, labels)


def test_attribute_columns_are_consistent(made):
    config, ds, _ = made
    m = config.max_objects
    for row in ds.iter_rows("train"):
        n = row["num_objects"]
        assert clevr.MIN_OBJECTS <= n <= m and row["category"] == "scene"
        for name, vocabulary in (("shape", clevr.SHAPES), ("colour", clevr.COLOURS), ("size", clevr.SIZES),
                                 ("material", clevr.MATERIALS)):
            assert row[name].shape == (m,) and set(row[name][:n]) <= set(range(len(vocabulary)))
            assert (row[name][n:] == -1).all()
        assert np.isnan(row["position"][n:]).all() and np.isnan(row["rotation"][n:]).all()
        things = _things(row)
        for i, a in enumerate(things):  # apart, on the floor, in the area
            assert np.abs(a.xy).max() <= clevr.AREA
            assert row["position"][i][2] == pytest.approx(clevr.asset(a.shape, a.size, a.colour, a.material)
                                                         .extents[2] / 2)
            for b in things[i + 1:]:
                assert np.linalg.norm(a.xy - b.xy) >= a.radius + b.radius + clevr.MIN_GAP
        R = row["camera_R"]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        eye = -R.T @ row["camera_t"]
        assert np.abs(eye - clevr.CAMERA).max() <= clevr.CAMERA_JITTER
        np.testing.assert_allclose(row["K"][0, 0], 350.0)


@pytest.mark.slow  # a process pool
def test_same_seed_same_fingerprint_with_two_workers(made, tmp_path):
    from generators.framework import make_dataset

    config, ds, _ = made
    result = make_dataset(Clevr(), config, str(tmp_path / "ds"), preset="tiny", workers=2)
    assert result.card.fingerprint == ds.card.fingerprint


def test_preview_shows_image_beside_its_masks(made, tmp_path):
    from generators.cli import main

    _, ds, out = made
    row = ds.get("test_ic", 0)
    tile = Clevr().annotate(row["image"].copy(), row)
    assert tile.shape == (128, 256, 3)
    assert Clevr().caption(row) == f"#0 n={row['num_objects']}"
    assert main(["preview", str(out), "--out", str(tmp_path / "sheet.png"), "--n", "4"]) == 0
