"""Multi-dSprites: the paper numbers, masks repainted from the stored attributes, determinism, preview."""

from __future__ import annotations

import numpy as np
import pytest

from generators.datasets.dsprites import (
    IODINE_TRAIN_IMAGES,
    MIN_COLOUR_DISTANCE,
    SHAPES,
    DSprites,
    DSpritesConfig,
    Sprite,
    paint,
)
from generators.errors import UsageError


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    from generators.dataset import open_dataset
    from generators.framework import make_dataset

    config = DSpritesConfig.preset("tiny")
    out = tmp_path_factory.mktemp("dsprites") / "ds"
    make_dataset(DSprites(), config, str(out), preset="tiny", workers=1)
    return config, open_dataset(out), out


def test_paper_preset_has_the_thesis_numbers():
    config = DSpritesConfig.preset("paper")
    assert (config.min_sprites, config.max_sprites) == (2, 5)
    assert (config.train_images, config.val_images, config.eval_images, IODINE_TRAIN_IMAGES) == (
        10_000, 500, 500, 13_900)
    rows = {}
    for spec in DSprites().plan(config):
        rows[spec.split] = rows.get(spec.split, 0) + spec.num_rows
    assert rows == {"train": 10_000, "val_ic": 500, "test_ic": 500}


@pytest.mark.parametrize("override", [{"min_sprites": 0}, {"min_sprites": 4, "max_sprites": 3},
                                      {"max_sprites": 11},
                                      {"train_images": 0, "val_images": 0, "eval_images": 0},
                                      {"train_images": -1}, {"min_visible_pixels": 0},
                                      {"images_per_shard": 0}])
def test_bad_configs_are_usage_errors(override):
    with pytest.raises(UsageError):
        DSpritesConfig.preset("tiny", **override)


def _sprites(row: dict) -> list[Sprite]:
    colours = np.round(row["colour"][:row["num_objects"]] * 255).astype(np.uint8)
    return [Sprite(SHAPES[row["shape"][k]], colours[k], row["scale"][k], row["position"][k],
                   row["rotation"][k]) for k in range(row["num_objects"])]


def test_masks_partition_the_image_and_are_the_painted_sprites(made):
    config, ds, _ = made
    assert ds.splits == ["train", "val_ic", "test_ic"]
    assert [ds.num_rows(s) for s in ds.splits] == [config.train_images, config.val_images, config.eval_images]
    images = {s: {r["image"].tobytes() for r in ds.iter_rows(s, ["image"])} for s in ds.splits}
    assert not images["val_ic"] & (images["train"] | images["test_ic"])  # held-out images
    counts = set()
    for split in ds.splits:
        for row in ds.iter_rows(split):
            n = row["num_objects"]
            counts.add(n)
            labels = row["mask"]
            assert labels.dtype == np.uint8 and labels.shape == (64, 64) and row["image"].shape == (64, 64, 3)
            pixels = np.bincount(labels.ravel(), minlength=n + 1)
            assert len(pixels) == n + 1  # labels 0 .. n only: one entity per pixel
            assert pixels[1:].min() >= config.min_visible_pixels
            background = np.round(row["background"] * 255).astype(np.uint8)
            image, repainted = paint(_sprites(row), background)
            np.testing.assert_array_equal(repainted, labels)
            np.testing.assert_array_equal(image, row["image"])


def test_attribute_columns_are_consistent(made):
    config, ds, _ = made
    m = config.max_sprites
    for row in ds.iter_rows("train"):
        n = row["num_objects"]
        assert config.min_sprites <= n <= m and row["scene"] >= 0 and row["category"] == "scene"
        assert row["shape"].shape == (m,) and set(row["shape"][:n]) <= set(range(len(SHAPES)))
        assert (row["shape"][n:] == -1).all()
        for name in ("colour", "scale", "position", "rotation"):
            assert np.isfinite(row[name][:n]).all() and np.isnan(row[name][n:]).all()
        assert ((0.5 <= row["scale"][:n]) & (row["scale"][:n] <= 1.0)).all()
        assert (np.linalg.norm(row["colour"][:n] - row["background"], axis=1) >= MIN_COLOUR_DISTANCE).all()


def test_masks_are_what_the_ari_code_takes(made):
    from benchmarks.metrics.clustering import ari, fg_ari

    _, ds, _ = made
    true = np.stack([r["mask"] for r in ds.iter_rows("train", ["mask"])])
    np.testing.assert_allclose(ari(true, true), 1.0)
    np.testing.assert_allclose(fg_ari(true, true), 1.0)


@pytest.mark.slow  # a process pool
def test_same_seed_same_fingerprint_with_two_workers(made, tmp_path):
    from generators.framework import make_dataset

    config, ds, _ = made
    result = make_dataset(DSprites(), config, str(tmp_path / "ds"), preset="tiny", workers=2)
    assert result.card.fingerprint == ds.card.fingerprint


def test_preview_shows_image_beside_its_masks(made, tmp_path):
    from generators.cli import main
    from generators.media import decode_png

    _, ds, out = made
    row = ds.get("train", 0)
    tile = DSprites().annotate(row["image"].copy(), row)
    assert tile.shape == (64, 128, 3)
    np.testing.assert_array_equal(tile[:, :64], row["image"])
    background = row["mask"] == 0
    assert len({tuple(p) for p in tile[:, 64:][~background]}) >= row["num_objects"]
    sheet = tmp_path / "sheet.png"
    assert main(["preview", str(out), "--out", str(sheet), "--n", "4"]) == 0
    assert decode_png(sheet.read_bytes()).ndim == 3
    assert main(["info", str(out)]) == 0
