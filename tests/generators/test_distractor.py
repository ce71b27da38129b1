"""Distractor: counts, splits, and the label checked against a re-rendering of the stored scene."""

from __future__ import annotations

import numpy as np
import pytest

from generators.datasets import turntable
from generators.datasets.distractor import Distractor, DistractorConfig, Geometry, balanced_chunks, interleave
from generators.errors import UsageError
from generators.features import Image


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    from generators.dataset import open_dataset
    from generators.framework import make_dataset

    config = DistractorConfig.preset("tiny")
    out = tmp_path_factory.mktemp("distractor") / "ds"
    make_dataset(Distractor(), config, str(out), preset="tiny", workers=1)
    return config, open_dataset(out), out


def test_paper_preset_has_the_thesis_numbers():
    config = DistractorConfig.preset("paper")
    assert len(config.train_categories) == 10 and config.test_categories == ("sofa", "vessel")
    assert config.objects_per_category == 1000 and config.views == 36 and config.size == 128
    splits = Distractor().splits(config)
    assert {k: len(v) for k, v in splits.items()} == {
        "train": 8000, "val_ic": 1000, "test_ic": 1000, "test_cc": 2000}
    assert sum(len(v) for v in splits.values()) * config.views == 432_000
    assert sum(s.num_rows for s in Distractor().plan(config)) == 432_000


def test_shards_interleave_categories_and_never_hold_one_object():
    objects = [(c, i) for c in "abc" for i in range(3)]
    assert interleave(objects)[:4] == [("a", 0), ("b", 0), ("c", 0), ("a", 1)]
    assert [len(g) for g in balanced_chunks(list(range(41)), 40)] == [20, 21]
    for spec in Distractor().plan(DistractorConfig.preset("small")):
        assert len(spec.payload) >= 2
        assert len({c for c, _ in spec.payload}) == (10 if spec.split != "test_cc" else 2)


@pytest.mark.parametrize("override", [{"size": 16}, {"held_out": 1.0}, {"objects_per_shard": 1},
                                      {"test_categories": ("car",)}, {"train_categories": ("dragon",)},
                                      {"renderer": "povray"}])
def test_bad_configs_are_usage_errors(override):
    with pytest.raises(UsageError):
        DistractorConfig.preset("tiny", **override)


def test_schema_counts_and_splits(made):
    config, ds, _ = made
    assert isinstance(ds.features["image"], Image) and ds.features["image"].channels == 1
    assert set(ds.splits) == {"train", "val_ic", "test_ic", "test_cc"}
    seen: dict[tuple[str, int], str] = {}
    for split in ds.splits:
        rows = list(ds.iter_rows(split, ["category", "object", "view", "distractor_category",
                                         "distractor_object"]))
        objects = {(r["category"], r["object"]) for r in rows}
        assert len(rows) == len(objects) * config.views
        for obj in objects:
            assert seen.setdefault(obj, split) == split  # every object in exactly one split
        distractors = {(r["distractor_category"], r["distractor_object"]) for r in rows}
        assert distractors <= objects  # drawn from the same split, never crossing it
        assert all((r["category"], r["object"]) != (r["distractor_category"], r["distractor_object"])
                   for r in rows)
    assert {c for c, _ in seen} == {"car", "chair", "sofa"}
    assert sum(1 for c, _ in seen if c == "sofa") == config.objects_per_category
    assert next(ds.iter_rows("train", ["image"]))["image"].shape == (config.size, config.size)


def _rerender(row: dict, config: DistractorConfig):
    from generators.render.raster import render, visibility

    cam = Geometry(config.size).camera
    assert np.allclose(cam.K, row["K"])
    scene = turntable.studio(cam)
    for instance_id, (prefix, cat, obj) in enumerate(
            [("", row["category"], row["object"]),
             ("distractor_", row["distractor_category"], row["distractor_object"])], start=1):
        asset = turntable.load_asset(cat, obj, config.asset_seed)
        scene.objects.append(turntable.place(cam, asset, row[f"{prefix}R"], row[f"{prefix}t"], instance_id))
    frame = render(scene)
    return frame, visibility(scene, frame)


def test_label_is_the_projected_origin_inside_the_queried_objects_mask(made):
    config, ds, _ = made
    for split in ds.splits:
        for row in ds.iter_rows(split):
            K, t = row["K"], row["t"]
            u, v, w = K @ t
            np.testing.assert_allclose(row["centre"], [u / w, v / w], atol=1e-9)
            frame, visible = _rerender(row, config)
            # The stored pixels are a rendering of the stored poses, and both objects are whole.
            assert np.abs(turntable.grey(frame.rgb).astype(int) - row["image"]).max() <= 1
            assert visible.min() > 0.99
            mask = frame.instance == 1
            ys, xs = np.nonzero(mask)
            np.testing.assert_allclose(row["mask_centroid"], [xs.mean(), ys.mean()], atol=0.75)
            # The centre lies on the object: inside its mask's bounding box, and on or next to it
            # (a bounding-box centre may fall in a gap, between a chair's legs).
            cu, cv = row["centre"]
            assert xs.min() <= cu <= xs.max() and ys.min() <= cv <= ys.max()
            near = mask[max(0, round(cv) - 3):round(cv) + 4, max(0, round(cu) - 3):round(cu) + 4]
            assert near.any()
            np.testing.assert_allclose(row["distractor_centre"],
                                       (K @ row["distractor_t"])[:2] / row["distractor_t"][2], atol=1e-9)
            R = row["R"]
            np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)


def test_mask_centroid_is_the_silhouettes_centroid_to_a_tenth_of_a_pixel(made):
    """Against the centroid of the instance mask of the same scene rendered 8 times finer."""
    from assets.procedural import make_object
    from generators.render.raster import render
    from generators.scene import Camera

    config, ds, _ = made
    s, size = 8, config.size
    coarse = Geometry(size).camera
    K = coarse.K.copy()
    K[:2, :2] *= s
    K[:2, 2] = (coarse.K[:2, 2] + 0.5) * s - 0.5  # pixel centres at integers: scale about (-0.5, -0.5)
    fine = Camera(K, size * s, size * s, coarse.world_to_camera)
    for row in list(ds.iter_rows("train"))[::5]:
        # A fresh asset: the raster backend binds cached meshes to the renderer of one image size.
        asset = make_object(row["category"], row["object"], config.asset_seed, normalize=True)
        scene = turntable.studio(fine)
        scene.objects = [turntable.place(fine, asset, row["R"], row["t"], 1)]
        ys, xs = np.nonzero(render(scene).instance == 1)
        expected = (np.array([xs.mean(), ys.mean()]) + 0.5) / s - 0.5
        np.testing.assert_allclose(row["mask_centroid"], expected, atol=0.15)


def test_preview_draws_the_target_dot(made, tmp_path):
    from generators.cli import main
    from generators.media import decode_png

    _, _, out = made
    sheet = tmp_path / "sheet.png"
    assert main(["preview", str(out), "--out", str(sheet), "--n", "4"]) == 0
    pixels = decode_png(sheet.read_bytes()).astype(int)
    green = (pixels[..., 1] > 150) & (pixels[..., 0] < 80) & (pixels[..., 2] < 80)
    assert green.sum() > 4 * 10  # one dot per tile (the images themselves are grey)
