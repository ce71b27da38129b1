import numpy as np
import pytest
from skimage.metrics import peak_signal_noise_ratio, structural_similarity

from benchmarks.metrics.images import psnr, ssim


def _images(shape, seed=0):
    rng = np.random.default_rng(seed)
    clean = rng.integers(0, 256, shape, dtype=np.uint8)
    noisy = np.clip(clean + rng.normal(0, 12, shape), 0, 255).astype(np.uint8)
    return clean, noisy


def test_identical_images():
    image, _ = _images((32, 32, 3))
    assert ssim(image, image) == pytest.approx(1.0)
    assert psnr(image, image) == np.inf


def test_psnr_hand_value():
    reference = np.full((8, 8, 3), 100, np.uint8)
    # every pixel off by one: MSE = 1, PSNR = 20 log10(255)
    assert psnr(reference + 1, reference) == pytest.approx(20 * np.log10(255))
    assert psnr(reference / 255 + 0.1, reference / 255, data_range=1.0) == pytest.approx(20.0)


def test_psnr_matches_scikit_image_per_image():
    clean, noisy = _images((5, 24, 20, 3))
    values = psnr(noisy, clean)
    assert values.shape == (5,)
    reference = [peak_signal_noise_ratio(c, n) for c, n in zip(clean, noisy, strict=True)]
    np.testing.assert_allclose(values, reference)
    grey = psnr(noisy[..., 0], clean[..., 0], channel_axis=None)
    reference = [peak_signal_noise_ratio(c, n) for c, n in zip(clean[..., 0], noisy[..., 0], strict=True)]
    np.testing.assert_allclose(grey, reference)


def test_ssim_is_scikit_image_with_the_wang_settings_per_image():
    clean, noisy = _images((3, 32, 28, 3), seed=1)
    values = ssim(noisy, clean)
    reference = [structural_similarity(n, c, data_range=255, channel_axis=-1, gaussian_weights=True,
                                       sigma=1.5, use_sample_covariance=False)
                 for c, n in zip(clean, noisy, strict=True)]
    np.testing.assert_allclose(values, reference)
    assert np.all(values < 0.99)
    more_noise = np.clip(clean + np.random.default_rng(2).normal(0, 60, clean.shape), 0, 255).astype(np.uint8)
    assert np.all(ssim(more_noise, clean) < values)


def test_float_images_default_to_a_unit_range():
    clean, noisy = _images((32, 32), seed=3)
    a, b = noisy / 255.0, clean / 255.0
    assert ssim(a, b, channel_axis=None) == pytest.approx(ssim(a, b, data_range=1.0, channel_axis=None))
    assert psnr(a, b, channel_axis=None) == pytest.approx(psnr(noisy, clean, channel_axis=None))
    with pytest.raises(ValueError):
        psnr(a * 2, b, channel_axis=None)  # outside [0, 1]: the range must be given
    with pytest.raises(ValueError):
        psnr(noisy.astype(np.int16), clean.astype(np.int16), channel_axis=None)
    with pytest.raises(ValueError):
        psnr(noisy, clean[:-1], channel_axis=None)
