"""ShapeNet2D: quaternion labels, the object layer, and re-renderings of the stored poses."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from generators.compositing import BLACK, composite
from generators.datasets import turntable
from generators.datasets.shapenet2d import ShapeNet2D, ShapeNet2DConfig
from generators.errors import UsageError
from tests.generators.test_shapenet1d import assert_same_image, check_objects_in_one_split, make, rerender


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    config = ShapeNet2DConfig.preset("tiny")
    return config, make(ShapeNet2D(), config, tmp_path_factory, "shapenet2d")


def _rx(a: float) -> np.ndarray:
    return Rotation.from_rotvec([a, 0.0, 0.0]).as_matrix()


def _ry(a: float) -> np.ndarray:
    return Rotation.from_rotvec([0.0, a, 0.0]).as_matrix()


def test_paper_preset_has_the_thesis_numbers():
    config = ShapeNet2DConfig.preset("paper")
    assert len(config.train_categories) == 27 and config.test_categories == ("piano", "bed", "bus")
    assert (config.objects_per_category, config.held_out_objects, config.test_cc_objects) == (60, 10, 20)
    assert config.size == 64 and config.views == 30
    assert config.azimuth_range_deg == (0.0, 180.0) and config.elevation_range_deg == (0.0, 30.0)


@pytest.mark.parametrize("override", [{"azimuth_range_deg": (90.0, 0.0)}, {"elevation_range_deg": (0.0,)},
                                      {"elevation_range_deg": (0.0, 95.0)}, {"renderer": "ray"}])
def test_bad_configs_are_usage_errors(override):
    with pytest.raises(UsageError):
        ShapeNet2DConfig.preset("tiny", **override)


def test_missing_background_folder_is_a_usage_error(tmp_path):
    with pytest.raises(UsageError):
        ShapeNet2D().plan(ShapeNet2DConfig.preset("tiny", backgrounds=str(tmp_path / "none")))


def test_schema_counts_and_splits(made):
    config, ds = made
    assert set(ds.splits) == {"train", "val_ic", "test_ic", "test_cc"}
    check_objects_in_one_split(ds, config.views)
    row = next(ds.iter_rows("train"))
    assert row["image"].shape == (64, 64, 3) and row["object_rgba"].shape == (64, 64, 4)


def test_quaternion_azimuth_and_elevation_describe_the_stored_pose(made):
    config, ds = made
    for split in ds.splits:
        for row in ds.iter_rows(split):
            a, e, q = row["azimuth"], row["elevation"], row["quaternion"]
            assert 0 <= a <= np.pi and 0 <= e <= np.radians(30)
            assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12) and q[0] >= 0
            relative = row["R"] @ row["canonical_R"].T
            # scipy is scalar-last; the dataset is scalar-first (w, x, y, z) with w >= 0
            ref = Rotation.from_matrix(relative).as_quat()[[3, 0, 1, 2]]
            np.testing.assert_allclose(q, ref if ref[0] >= 0 else -ref, atol=1e-9)
            # The camera raised by e tilts the view about camera x; the object turned by a about
            # its up axis turns it about camera -y.
            np.testing.assert_allclose(relative, _rx(e) @ _ry(-a), atol=1e-9)
            # The stored pose reproduces the object layer (its coverage and its premultiplied
            # colour) and the composite shows the object layer where the object covers a pixel.
            frame = rerender(row, config, e, background=BLACK)
            rgba = row["object_rgba"]
            assert_same_image(frame.alpha, rgba[..., 3])
            assert_same_image(frame.rgb, np.round(rgba[..., :3] * (rgba[..., 3:] / 255.0)))
            # Independently of any renderer: the object's vertices projected with the stored pose
            # and K span the object layer's silhouette.
            asset = turntable.load_asset(row["category"], row["object"], config.asset_seed)
            uvw = (asset.mesh.vertices @ row["R"].T + row["t"]) @ row["K"].T
            uv = uvw[:, :2] / uvw[:, 2:]
            ys, xs = np.nonzero(rgba[..., 3] > 127)
            np.testing.assert_allclose([xs.min(), ys.min()], uv.min(0), atol=1.5)
            np.testing.assert_allclose([xs.max(), ys.max()], uv.max(0), atol=1.5)
            inside = rgba[..., 3] == 255
            np.testing.assert_array_equal(row["image"][inside], rgba[..., :3][inside])


def test_card_gives_the_axes_the_angles_turn_the_label_about(made):
    """R @ canonical_R.T = A(e) B(a): A turns about the card's elevation axis, B about its azimuth
    axis, both fixed in the camera frame (what a task augmentation shifting the angles needs)."""
    _, ds = made
    frame = ds.card.labels["quaternion"]
    assert frame["order"] == "wxyz"
    elevation_axis, azimuth_axis = np.array(frame["elevation_axis"]), np.array(frame["azimuth_axis"])
    for row in ds.iter_rows("train", ["R", "canonical_R", "azimuth", "elevation"]):
        A = Rotation.from_rotvec(row["elevation"] * elevation_axis).as_matrix()
        B = Rotation.from_rotvec(row["azimuth"] * azimuth_axis).as_matrix()
        np.testing.assert_allclose(row["R"] @ row["canonical_R"].T, A @ B, atol=1e-9)


def test_composite_is_the_over_operator():
    rng = np.random.default_rng(0)
    alpha = rng.integers(0, 256, (8, 8)).astype(np.uint8)
    colour = rng.integers(0, 256, (8, 8, 3)).astype(np.float64)
    premultiplied = np.round(colour * alpha[..., None] / 255).astype(np.uint8)
    background = rng.integers(0, 256, (8, 8, 3)).astype(np.uint8)
    image, rgba = composite(premultiplied, alpha, background)
    a = alpha[..., None] / 255.0
    again = rgba[..., :3] * a + background * (1 - a)  # what a loader does with the object layer
    assert np.abs(again - image).max() <= 1.0
    assert np.array_equal(rgba[..., 3], alpha)


def test_backgrounds_differ_between_views(made):
    _, ds = made
    rows = list(ds.iter_rows("train", ["image", "object_rgba"]))[:3]
    corners = [r["image"][:8, :8].astype(int) for r in rows if r["object_rgba"][:8, :8, 3].max() == 0]
    assert len(corners) >= 2 and np.abs(corners[0] - corners[1]).mean() > 1
