"""DA: deterministic under a generator, geometry that labels can follow, each augmenter in its range."""

import pytest
import torch

from baselines.augment import DataAugmentation, PointMap, _box_blur, warp


def blobs(centres: torch.Tensor, size: int = 48, sigma: float = 1.5) -> torch.Tensor:
    """(N, 1, size, size) images, black but for a Gaussian blob at each (u, v), pixel i centred at i."""
    v, u = torch.meshgrid(torch.arange(size, dtype=torch.float32), torch.arange(size, dtype=torch.float32),
                          indexing="ij")
    d2 = (u - centres[:, 0, None, None]) ** 2 + (v - centres[:, 1, None, None]) ** 2
    return torch.exp(-d2 / (2 * sigma**2))[:, None]


def blob_centre(image: torch.Tensor, radius: int = 5) -> torch.Tensor:
    """(u, v) centroid of the intensity within ``radius`` of the brightest pixel of a (1, H, W) image."""
    h, w = image.shape[-2:]
    peak = int(image.flatten().argmax())
    pv, pu = divmod(peak, w)
    v0, v1 = max(0, pv - radius), min(h, pv + radius + 1)
    u0, u1 = max(0, pu - radius), min(w, pu + radius + 1)
    patch = image[0, v0:v1, u0:u1]
    v, u = torch.meshgrid(torch.arange(v0, v1, dtype=torch.float32),
                          torch.arange(u0, u1, dtype=torch.float32), indexing="ij")
    return torch.stack([(patch * u).sum(), (patch * v).sum()]) / patch.sum()


def test_same_generator_state_same_images_and_maps_another_differs():
    images = torch.rand(12, 3, 16, 16, generator=torch.Generator().manual_seed(0))
    da = DataAugmentation(photometric=True)
    a, ma = da(images, torch.Generator().manual_seed(7))
    b, mb = da(images, torch.Generator().manual_seed(7))
    c, _ = da(images, torch.Generator().manual_seed(8))
    assert torch.equal(a, b) and torch.equal(ma.scale, mb.scale) and torch.equal(ma.shift, mb.shift)
    assert not torch.equal(a, c) and not torch.equal(a, images)
    assert a.shape == images.shape and float(a.min()) >= 0 and float(a.max()) <= 1


@pytest.mark.parametrize("crop_and_pad", [False, True])
def test_blob_centres_move_exactly_as_the_point_map_says(crop_and_pad):
    g = torch.Generator().manual_seed(1)
    centres = 16 + 16 * torch.rand(40, 2, generator=g)  # inside the middle, so no blob leaves the image
    da = DataAugmentation(crop_and_pad=crop_and_pad, dropout=False, probability=1.0)
    out, maps = da(blobs(centres), torch.Generator().manual_seed(2))
    # the same draws on black images give the fill alone: the difference is the moved blob
    fill, _ = da(torch.zeros(40, 1, 48, 48), torch.Generator().manual_seed(2))
    moved = maps.apply(centres, 48, 48)
    found = torch.stack([blob_centre(image) for image in out - fill])
    assert (moved - centres).abs().max() > 2  # the images did move
    assert torch.allclose(found, moved, atol=0.2)  # and the labels follow them (index-centred pixels)


def test_affine_scales_and_translates_within_the_thesis_ranges():
    da = DataAugmentation(crop_and_pad=False, dropout=False, probability=1.0)
    _, maps = da(torch.zeros(500, 1, 8, 8), torch.Generator().manual_seed(2))
    assert 0.8 <= float(maps.scale.min()) and float(maps.scale.max()) <= 1.2
    assert float(maps.shift.abs().max()) <= 0.2 + 1e-6  # 10 % of the side; the side is 2 normalised units
    assert float(maps.shift.abs().max()) > 0.18 and float(maps.scale.max()) > 1.18  # ranges are used


def test_pad_fill_is_a_constant_or_the_edge():
    image = torch.zeros(2, 1, 10, 10)
    image[:, :, :, 0] = 1.0  # a bright left column
    scale, shift = torch.full((2, 2), 0.8), torch.zeros(2, 2)  # shrink: new pixels at every border
    out = warp(image, scale, shift, torch.tensor([0.25, 0.25]), torch.tensor([False, True]))
    assert out[0, 0, 5, 0] == 0.25 and out[0, 0, 0, 5] == 0.25  # constant fill
    assert out[1, 0, 5, 0] == 1.0 and out[1, 0, 0, 5] == 0.0  # edge fill: the nearest source pixel


def test_probability_zero_is_the_identity():
    images = torch.rand(6, 1, 12, 12, generator=torch.Generator().manual_seed(3))
    out, maps = DataAugmentation(photometric=True, probability=0.0)(images, torch.Generator().manual_seed(0))
    assert torch.equal(out, images) and torch.equal(maps.scale, PointMap.identity(6).scale)


def test_dropout_zeroes_one_to_ten_percent():
    images = torch.ones(400, 1, 64, 64)
    da = DataAugmentation(crop_and_pad=False, affine=False, dropout=True, probability=1.0)
    out, _ = da(images, torch.Generator().manual_seed(4))
    dropped = (out == 0).float().mean((1, 2, 3))
    assert set(torch.unique(out).tolist()) <= {0.0, 1.0}
    assert float(dropped.mean()) == pytest.approx(0.055, abs=0.015)  # the mean of U(1 %, 10 %)
    assert float(dropped.max()) < 0.4 and float((dropped > 0).float().mean()) > 0.8


def test_photometric_changes_stay_in_their_ranges():
    level = 0.5
    images = torch.full((300, 3, 8, 8), level)
    da = DataAugmentation(crop_and_pad=False, affine=False, dropout=False, photometric=True, probability=1.0)
    out, _ = da(images, torch.Generator().manual_seed(5))
    values = out[:, 0, 4, 4]
    # gamma in [0.5, 2] then brightness in [-30, 30] / 255; a constant image is left constant by the blur
    low, high = level**2 - 30 / 255, level**0.5 + 30 / 255
    assert float(values.min()) >= low - 1e-6 and float(values.max()) <= high + 1e-6
    assert torch.equal(out, out[:, :, :1, :1].expand_as(out))


def test_average_blur_is_a_k_by_k_box_anchored_as_opencv_does():
    impulse = torch.zeros(1, 1, 7, 7)
    impulse[0, 0, 3, 3] = 1.0
    three = _box_blur(impulse, 3)[0, 0]
    assert torch.allclose(three[2:5, 2:5], torch.full((3, 3), 1 / 9))
    assert float(three.sum()) == pytest.approx(1)
    two = _box_blur(impulse, 2)[0, 0]  # the window covers the pixel and the one before it, each axis
    assert torch.allclose(two[3:5, 3:5], torch.full((2, 2), 1 / 4)) and float(two.sum()) == pytest.approx(1)
    assert torch.equal(_box_blur(impulse, 1), impulse)
