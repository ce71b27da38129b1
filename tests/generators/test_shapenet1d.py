"""ShapeNet1D: the thesis' splits and sizes, and the label checked against re-renderings."""

from __future__ import annotations

import numpy as np
import pytest

from generators.datasets import turntable
from generators.datasets.shapenet1d import ELEVATION, ShapeNet1D, ShapeNet1DConfig, pose_splits
from generators.errors import UsageError
from generators.rotations import rot_z


def make(recipe, config, tmp_path_factory, name: str):
    from generators.dataset import open_dataset
    from generators.framework import make_dataset

    out = tmp_path_factory.mktemp(name) / "ds"
    make_dataset(recipe, config, str(out), preset="tiny", workers=1)
    return open_dataset(out)


def rerender(row: dict, config, elevation: float, R: np.ndarray | None = None, background=turntable.WHITE):
    """The raster frame of the row's object at its stored pose (or at rotation ``R``)."""
    from generators.render.raster import render

    cam = turntable.camera(config.size, turntable.DISTANCE, elevation)
    np.testing.assert_allclose(cam.K, row["K"], atol=1e-12)
    scene = turntable.studio(cam, background)
    asset = turntable.load_asset(row["category"], row["object"], config.asset_seed)
    scene.objects = [turntable.place(cam, asset, row["R"] if R is None else R, row["t"])]
    return render(scene, instances=False)


def assert_same_image(a: np.ndarray, b: np.ndarray) -> None:
    """Equal up to rounding, and up to a few edge pixels that a pose differing in the last bits
    of its floats may flip."""
    diff = np.abs(a.astype(int) - b.astype(int))
    assert (diff > 1).mean() < 0.005 and diff.mean() < 0.2


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max(1, (a | b).sum()))


def check_objects_in_one_split(ds, views: int) -> dict[tuple[str, int], str]:
    seen: dict[tuple[str, int], str] = {}
    for split in ds.splits:
        rows = list(ds.iter_rows(split, ["category", "object", "view"]))
        objects = {(r["category"], r["object"]) for r in rows}
        assert len(rows) == len(objects) * views
        assert sorted(r["view"] for r in rows) == sorted(list(range(views)) * len(objects))
        for obj in objects:
            assert seen.setdefault(obj, split) == split
    return seen


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    config = ShapeNet1DConfig.preset("tiny")
    return config, make(ShapeNet1D(), config, tmp_path_factory, "shapenet1d")


def test_paper_preset_has_the_thesis_numbers():
    config = ShapeNet1DConfig.preset("paper")
    assert len(config.train_categories) == 27 and config.test_categories == ("piano", "bed", "bus")
    assert config.size == 128 and config.views == 50
    counts = {k: len(v) for k, v in pose_splits(config).items()}
    assert counts == {"train": 27 * 50, "val_ic": 27 * 5, "test_ic": 27 * 5, "test_cc": 3 * 20}
    for size, per_category in (("S", 10), ("M", 30), ("L", 50)):
        splits = pose_splits(ShapeNet1DConfig.preset("paper", training_size=size))
        assert len(splits["train"]) == 27 * per_category
        assert splits["test_ic"] == pose_splits(config)["test_ic"]  # the same evaluation objects
    assert ShapeNet1D().dirname(ShapeNet1DConfig.preset("paper", training_size="S"), "paper") == \
        "shapenet1d-S-paper"


@pytest.mark.parametrize("override", [{"size": 8}, {"views": 0}, {"held_out_objects": 7},
                                      {"training_size": "XL"}, {"test_categories": ("car",)}])
def test_bad_configs_are_usage_errors(override):
    with pytest.raises(UsageError):
        ShapeNet1DConfig.preset("small", **override)


def test_schema_counts_and_splits(made):
    config, ds = made
    assert set(ds.splits) == {"train", "val_ic", "test_ic", "test_cc"}
    seen = check_objects_in_one_split(ds, config.views)
    assert sum(1 for c, _ in seen if c == "bus") == config.test_cc_objects
    assert ds.features["image"].channels == 1


def test_label_is_the_azimuth_of_the_stored_pose_relative_to_the_canonical_pose(made):
    config, ds = made
    assert ds.card.labels == {"azimuth": {"range": [0.0, 2 * np.pi], "period": 2 * np.pi}}
    canonical: dict = {}
    for split in ds.splits:
        for row in ds.iter_rows(split):
            azimuth = row["azimuth"]
            assert 0 <= azimuth < 2 * np.pi
            # One canonical pose per object; the stored pose is it turned by the label about z.
            R0 = canonical.setdefault((row["category"], row["object"]), row["canonical_R"])
            np.testing.assert_array_equal(R0, row["canonical_R"])
            relative = R0.T @ row["R"]
            np.testing.assert_allclose(relative, rot_z(azimuth), atol=1e-9)
            assert np.mod(np.arctan2(relative[1, 0], relative[0, 0]), 2 * np.pi) == pytest.approx(azimuth)
            # Rendering the object at the pose the label implies reproduces the stored image.
            from_label = rerender(row, config, ELEVATION, R0 @ rot_z(azimuth))
            assert_same_image(turntable.grey(from_label.rgb), row["image"])
            assert iou(from_label.depth > 0, rerender(row, config, ELEVATION).depth > 0) > 0.99
    # Canonical azimuths differ from object to object.
    assert len({round(float(np.arctan2(R[1, 0], R[0, 0])), 6) for R in canonical.values()}) == len(canonical)


def test_a_shard_is_a_function_of_its_seed_alone(made):
    from generators.recipe import number_shards, shard_rng

    config, ds = made
    spec = number_shards(ShapeNet1D().plan(config))[-1]
    np.random.seed(1)  # global random state must not matter
    first = list(ShapeNet1D().make_shard(config, spec, shard_rng(0, spec.index)))
    np.random.seed(2)
    second = list(ShapeNet1D().make_shard(config, spec, shard_rng(0, spec.index)))
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a["image"], b["image"])
        assert a["azimuth"] == b["azimuth"]
    stored = list(ds.iter_rows(spec.split, ["azimuth"]))[-len(first):]
    assert [r["azimuth"] for r in stored] == [a["azimuth"] for a in first]


def test_preview_draws_the_angle(made):
    from generators.preview import contact_sheet

    _, ds = made
    sheet = contact_sheet(ds, n=4)
    red = (sheet[..., 0] > 180) & (sheet[..., 1] < 80) & (sheet[..., 2] < 80)
    assert red.sum() > 4 * 10
