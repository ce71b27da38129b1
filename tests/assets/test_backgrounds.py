"""Backgrounds: shapes and dtypes, determinism, variety, the skimage photographs, user folders."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from assets.procedural import AssetError
from assets.procedural.backgrounds import KINDS, PHOTOS, procedural_background, real_background


def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(7,)))


def test_photos_ship_inside_the_installed_scikit_image():
    import skimage.data

    # Each loader reads a file of the same name from the wheel (no pooch, no network).
    shipped = {p.stem for p in Path(skimage.data.__file__).parent.iterdir()}
    assert set(PHOTOS) <= shipped
    assert {"astronaut", "chelsea", "coffee", "rocket", "camera", "brick"} <= set(PHOTOS)


@pytest.mark.parametrize("size", [64, (48, 80), (90, 30)])
def test_real_background_shape_dtype_and_determinism(size):
    shape = (size, size) if isinstance(size, int) else size
    for seed in range(4):
        image = real_background(_rng(seed), size)
        assert image.shape == (*shape, 3) and image.dtype == np.uint8
        np.testing.assert_array_equal(image, real_background(_rng(seed), size))


def test_real_background_varies_and_uses_many_photographs():
    images = [real_background(_rng(seed), 32) for seed in range(40)]
    assert len({image.tobytes() for image in images}) == 40
    means = np.array([image.reshape(-1, 3).mean(0) for image in images])
    assert means.std(0).min() > 5.0  # not one picture with tiny changes
    coloured = [np.abs(np.diff(image.astype(int), axis=-1)).mean() for image in images]
    assert max(coloured) > 10.0 and min(coloured) < 10.0  # colour photographs and grey textures


def test_real_background_reads_a_user_folder(tmp_path):
    import imageio.v3 as iio

    (tmp_path / "a" / "abbey").mkdir(parents=True)
    (tmp_path / "b").mkdir()
    iio.imwrite(tmp_path / "a" / "abbey" / "red.png", np.full((40, 50, 3), (250, 0, 0), np.uint8))
    iio.imwrite(tmp_path / "b" / "grey.jpg", np.full((30, 60), 128, np.uint8))
    iio.imwrite(tmp_path / "b" / "alpha.png", np.full((20, 20, 4), (0, 0, 250, 255), np.uint8))
    (tmp_path / "b" / "readme.txt").write_text("not an image")
    seen = set()
    for seed in range(30):
        image = real_background(_rng(seed), (16, 24), folder=tmp_path)
        assert image.shape == (16, 24, 3) and image.dtype == np.uint8
        np.testing.assert_array_equal(image, real_background(_rng(seed), (16, 24), folder=str(tmp_path)))
        r, g, b = image.reshape(-1, 3).mean(0)
        seen.add("red" if r > 2 * max(g, b) else "blue" if b > 2 * max(r, g) else "grey")
    assert seen == {"red", "grey", "blue"}


def test_user_folder_errors(tmp_path):
    with pytest.raises(AssetError, match="does not exist"):
        real_background(_rng(0), 8, folder=tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(AssetError, match="has no images"):
        real_background(_rng(0), 8, folder=tmp_path / "empty")


@pytest.mark.parametrize("kind", KINDS)
def test_procedural_background_each_kind(kind):
    for size, shape in [(40, (40, 40)), ((30, 70), (30, 70))]:
        image = procedural_background(_rng(1), size, kind)
        assert image.shape == (*shape, 3) and image.dtype == np.uint8
        np.testing.assert_array_equal(image, procedural_background(_rng(1), size, kind))
        assert image.reshape(-1, 3).std(0).max() > 3.0  # a pattern, not a flat colour
    variants = {procedural_background(_rng(seed), 32, kind).tobytes() for seed in range(8)}
    assert len(variants) == 8


def test_procedural_background_draws_every_kind():
    images = [procedural_background(_rng(seed), 24) for seed in range(60)]
    assert len({image.tobytes() for image in images}) == 60
    # Kind is the first draw: replaying the generator's first integer names the kind used.
    kinds = {KINDS[_rng(seed).integers(len(KINDS))] for seed in range(60)}
    assert kinds == set(KINDS)
    for seed in range(6):
        kind = KINDS[_rng(seed).integers(len(KINDS))]
        rng = _rng(seed)
        rng.integers(len(KINDS))
        expected = procedural_background(rng, 24, kind)
        np.testing.assert_array_equal(procedural_background(_rng(seed), 24), expected)


def test_same_generator_state_same_image_and_the_state_advances():
    rng = _rng(3)
    first, second = procedural_background(rng, 16), procedural_background(rng, 16)
    assert not np.array_equal(first, second)
    np.testing.assert_array_equal(first, procedural_background(_rng(3), 16))


def test_bad_arguments():
    with pytest.raises(AssetError, match="unknown background kind"):
        procedural_background(_rng(0), 8, "plasma")
    with pytest.raises(AssetError, match="positive"):
        procedural_background(_rng(0), (0, 8))
