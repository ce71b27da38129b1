"""Image-reconstruction quality: PSNR and SSIM, one value per image.

Images are (..., H, W, C) with the channels last (``channel_axis=-1``, e.g. RGB) or (..., H, W)
grey (``channel_axis=None``); leading axes are a batch. The prediction and the reference have the
same shape and dtype.

``data_range`` is the span of possible pixel values (max - min), which both metrics need. Given
None it follows the reference's dtype: 255 for uint8, the maximum for other unsigned integers
(65535 for uint16), and 1.0 for floats, which must then lie in [0, 1]; anything else (signed
integers, floats outside [0, 1]) must pass it explicitly. This is scikit-image's rule, except that
for floats it never guesses a [-1, 1] range.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _prepare(image: ArrayLike, reference: ArrayLike, data_range: float | None, channel_axis: int | None):
    image, reference = np.asarray(image), np.asarray(reference)
    if image.shape != reference.shape:
        raise ValueError(f"image and reference differ in shape: {image.shape} vs {reference.shape}")
    if channel_axis not in (-1, None):
        raise ValueError("channel_axis must be -1 (channels last) or None (grey)")
    if image.ndim < (3 if channel_axis == -1 else 2):
        raise ValueError(f"an image is (H, W, C) with channel_axis=-1 or (H, W) with None, got {image.shape}")
    if data_range is None:
        if image.dtype != reference.dtype:
            raise ValueError(f"give data_range for images of two dtypes ({image.dtype}, {reference.dtype})")
        if np.issubdtype(reference.dtype, np.unsignedinteger):
            data_range = float(np.iinfo(reference.dtype).max)
        elif np.issubdtype(reference.dtype, np.floating):
            if min(image.min(), reference.min()) < 0 or max(image.max(), reference.max()) > 1:
                raise ValueError("float images outside [0, 1] need an explicit data_range")
            data_range = 1.0
        else:
            raise ValueError(f"give data_range for {reference.dtype} images")
    image_axes = 3 if channel_axis == -1 else 2
    return image.astype(np.float64), reference.astype(np.float64), float(data_range), image_axes


def psnr(image: ArrayLike, reference: ArrayLike, data_range: float | None = None,
         channel_axis: int | None = -1) -> float | NDArray[np.float64]:
    """Peak signal-to-noise ratio, dB: 10 log10(data_range^2 / MSE), MSE over all pixels and channels.

    Identical images give +inf. The same value as ``skimage.metrics.peak_signal_noise_ratio``,
    computed for the whole batch at once. Returns a float for one image, else the batch shape.
    """
    image, reference, data_range, image_axes = _prepare(image, reference, data_range, channel_axis)
    axes = tuple(range(image.ndim - image_axes, image.ndim))
    mse = np.mean((image - reference) ** 2, axis=axes)
    with np.errstate(divide="ignore"):
        value = 10 * np.log10(data_range**2 / mse)
    return float(value) if value.ndim == 0 else value


def ssim(image: ArrayLike, reference: ArrayLike, data_range: float | None = None,
         channel_axis: int | None = -1) -> float | NDArray[np.float64]:
    """Structural similarity (Wang et al., 2004), mean over the image (and channels), in [-1, 1].

    ``skimage.metrics.structural_similarity`` with the settings that reproduce Wang et al.:
    an 11 x 11 Gaussian window with sigma 1.5 and population covariances. Images must be at least
    11 pixels on each side. Returns a float for one image, else the batch shape.
    """
    from skimage.metrics import structural_similarity

    image, reference, data_range, image_axes = _prepare(image, reference, data_range, channel_axis)
    batch = image.shape[: image.ndim - image_axes]
    shape = image.shape[image.ndim - image_axes:]
    flat_image, flat_reference = image.reshape(-1, *shape), reference.reshape(-1, *shape)
    values = np.array([
        structural_similarity(a, b, data_range=data_range, channel_axis=channel_axis,
                              gaussian_weights=True, sigma=1.5, use_sample_covariance=False)
        for a, b in zip(flat_image, flat_reference, strict=True)
    ])
    return float(values[0]) if batch == () else values.reshape(batch)
