"""Background images to render objects in front of: real photographs and procedural textures.

    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(shard, sample)))
    image = real_background(rng, (480, 640))                   # a skimage photograph
    image = real_background(rng, 256, folder="/data/SUN2012")   # or a folder of your own
    image = procedural_background(rng, 256)                     # or noise, gradients, shapes ...

Every function returns a uint8 (H, W, 3) image and is a pure function of the generator's state
(and the folder's contents): the same state gives the same bytes. ``size`` is an int for a
square image or (height, width).

Photographs: `PHOTOS` lists the natural photographs that scikit-image ships inside its wheel
(``skimage/data/*.png``), so they load without pooch or a network. Its microscopy, astronomy,
retina and synthetic test images are left out, and so is ``cat`` (the same picture as
``chelsea``). Greyscale photographs (textures such as brick and grass, and scenes) become grey
RGB before the colour jitter tints them.
"""

from __future__ import annotations

from functools import cache, lru_cache
from pathlib import Path

import numpy as np

from assets.procedural.errors import AssetError
from assets.procedural.textures import fractal_noise

# scikit-image loader name -> whether it is colour. All are files in the installed package.
PHOTOS: dict[str, bool] = {
    "astronaut": True,
    "chelsea": True,
    "coffee": True,
    "rocket": True,
    "motorcycle_left": True,
    "camera": False,
    "brick": False,
    "grass": False,
    "gravel": False,
    "moon": False,
    "coins": False,
}

IMAGE_SUFFIXES: tuple[str, ...] = (".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp")

KINDS: tuple[str, ...] = ("noise", "linear_gradient", "radial_gradient", "shapes", "stripes", "checker")

# A crop covers this fraction range of the photograph's shorter side.
_CROP_FRACTION = (0.3, 1.0)


def real_background(
    rng: np.random.Generator, size: int | tuple[int, int], folder: str | Path | None = None
) -> np.ndarray:
    """A random crop of a photograph, resized to ``size``, maybe flipped, colour-jittered.

    The photograph is drawn from `PHOTOS`, or from the images under ``folder`` (searched
    recursively, sorted by relative path; e.g. SUN2012's ``Images/``) when one is given. The
    crop has the output's aspect ratio and 30-100% of the photograph's shorter side; then a
    horizontal flip with probability 1/2, brightness x[0.7, 1.3], contrast x[0.7, 1.3],
    saturation x[0.5, 1.5] and a per-channel gain in [0.9, 1.1].
    """
    height, width = _size(size)
    if folder is None:
        photo = _photo(sorted(PHOTOS)[rng.integers(len(PHOTOS))])
    else:
        files = _images_in(str(Path(folder).resolve()))
        photo = _read_image(files[rng.integers(len(files))])
    crop = _random_crop(rng, photo, height / width)
    image = _resize(crop, height, width)
    if rng.random() < 0.5:
        image = image[:, ::-1]
    return _jitter(rng, image)


def procedural_background(
    rng: np.random.Generator, size: int | tuple[int, int], kind: str | None = None
) -> np.ndarray:
    """A procedural texture: one of `KINDS` (drawn uniformly when ``kind`` is None).

    noise: fractal value noise between two random colours. linear_gradient / radial_gradient:
    two or three colour stops along a random direction / from a random centre. shapes: 5-40
    random filled circles, rectangles and triangles over a solid colour. stripes: bands of two
    colours at a random angle and period. checker: a random-size, rotated checkerboard.
    """
    height, width = _size(size)
    if kind is None:
        kind = KINDS[rng.integers(len(KINDS))]
    if kind not in KINDS:
        raise AssetError(f"unknown background kind {kind!r} (choose from: {', '.join(KINDS)})")
    image = _BUILDERS[kind](rng, height, width)
    return np.ascontiguousarray(np.clip(np.round(image * 255.0), 0, 255).astype(np.uint8))


def _size(size: int | tuple[int, int]) -> tuple[int, int]:
    height, width = (size, size) if isinstance(size, int | np.integer) else tuple(size)
    if not (int(height) >= 1 and int(width) >= 1):
        raise AssetError(f"background size must be positive, got {size!r}")
    return int(height), int(width)


# --------------------------------------------------------------------------------------------
# Photographs
# --------------------------------------------------------------------------------------------


@cache
def _photo(name: str) -> np.ndarray:
    import skimage.data  # lazy: loading photographs is the only use of skimage.data

    if name == "motorcycle_left":
        image = skimage.data.stereo_motorcycle()[0]
    else:
        image = getattr(skimage.data, name)()
    image = _as_rgb(image)
    image.setflags(write=False)  # shared by every call through the cache
    return image


@lru_cache(maxsize=16)
def _images_in(folder: str) -> tuple[Path, ...]:
    root = Path(folder)
    if not root.is_dir():
        raise AssetError(f"background folder {folder!r} does not exist or is not a folder")
    files = sorted(
        (p for p in root.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file()),
        key=lambda p: p.relative_to(root).as_posix(),
    )
    if not files:
        raise AssetError(f"background folder {folder!r} has no images ({', '.join(IMAGE_SUFFIXES)})")
    return tuple(files)


def _read_image(path: Path) -> np.ndarray:
    import imageio.v3 as iio  # a scikit-image dependency

    try:
        image = iio.imread(path)
    except Exception as exc:  # any decoder error means a bad file in the user's folder
        raise AssetError(f"cannot read background image {str(path)!r}: {exc}") from exc
    return _as_rgb(image)


def _as_rgb(image: np.ndarray) -> np.ndarray:
    """uint8 (H, W, 3) from a grey, grey+alpha, RGB or RGBA image of any integer/float type."""
    image = np.asarray(image)
    if image.ndim == 3 and image.shape[0] in (1, 3, 4) and image.shape[-1] not in (1, 3, 4):
        image = np.moveaxis(image, 0, -1)  # e.g. a multi-page read
    if image.dtype == np.uint16:
        image = (image // 257).astype(np.uint8)
    elif image.dtype != np.uint8:
        image = np.clip(np.round(np.asarray(image, dtype=np.float64) * 255.0), 0, 255).astype(np.uint8)
    if image.ndim == 2:
        image = image[..., None]
    channels = image.shape[-1]
    if channels in (1, 2):
        image = np.repeat(image[..., :1], 3, axis=-1)
    return np.ascontiguousarray(image[..., :3])


def _random_crop(rng: np.random.Generator, photo: np.ndarray, aspect: float) -> np.ndarray:
    """A crop with height / width == ``aspect`` (up to rounding) at a random place and size."""
    ph, pw = photo.shape[:2]
    fraction = rng.uniform(*_CROP_FRACTION)
    # Largest crop of this aspect that fits, then shrunk by `fraction`.
    h_max = min(ph, pw * aspect)
    h = max(1, int(round(fraction * h_max)))
    w = max(1, min(pw, int(round(h / aspect))))
    top = int(rng.integers(ph - h + 1))
    left = int(rng.integers(pw - w + 1))
    return photo[top : top + h, left : left + w]


def _resize(image: np.ndarray, height: int, width: int) -> np.ndarray:
    """Resize to float in [0, 1]: area averaging when shrinking (no aliasing), bilinear when
    enlarging. OpenCV: ~100x faster than scikit-image's anti-aliased resize at 64x64."""
    import cv2

    if image.shape[:2] != (height, width):
        shrink = height < image.shape[0] and width < image.shape[1]
        method = cv2.INTER_AREA if shrink else cv2.INTER_LINEAR
        image = cv2.resize(image, (width, height), interpolation=method)
    return image.astype(np.float64) / 255.0


def _jitter(rng: np.random.Generator, image: np.ndarray) -> np.ndarray:
    """Colour jitter of a float image in [0, 1] -> uint8."""
    brightness, contrast, saturation = rng.uniform([0.7, 0.7, 0.5], [1.3, 1.3, 1.5])
    gain = rng.uniform(0.9, 1.1, 3)
    grey = image @ np.array([0.299, 0.587, 0.114])
    image = grey[..., None] + saturation * (image - grey[..., None])
    image = grey.mean() + contrast * (image - grey.mean())
    image = image * brightness * gain
    return np.ascontiguousarray(np.clip(np.round(image * 255.0), 0, 255).astype(np.uint8))


# --------------------------------------------------------------------------------------------
# Procedural textures (float RGB in [0, 1]; the caller quantises)
# --------------------------------------------------------------------------------------------


def _colors(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 3) random colours (any hue, moderate saturation), spread in value so that
    patterns stay visible."""
    from skimage.color import hsv2rgb

    hue, saturation = rng.uniform(0.0, 1.0, n), rng.uniform(0.1, 0.8, n)
    value = np.linspace(0.2, 0.95, n)[rng.permutation(n)]
    return hsv2rgb(np.stack([hue, saturation, value], -1)[None])[0]


def _grid(height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel-centre coordinates scaled so that the longer side spans [0, 1]."""
    scale = max(height, width)
    y, x = np.mgrid[:height, :width]
    return (y + 0.5) / scale, (x + 0.5) / scale


def _blend(weight: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (1.0 - weight)[..., None] * a + weight[..., None] * b


def _noise(rng: np.random.Generator, height: int, width: int) -> np.ndarray:
    a, b = _colors(rng, 2)
    cells = int(rng.integers(2, 9))
    return _blend(fractal_noise(rng, (height, width), cells, octaves=int(rng.integers(3, 6))), a, b)


def _stops(rng: np.random.Generator, t: np.ndarray) -> np.ndarray:
    """Piecewise-linear colour ramp over t in [0, 1] with 2 or 3 random colours."""
    colors = _colors(rng, int(rng.integers(2, 4)))
    positions = np.linspace(0.0, 1.0, len(colors))
    return np.stack([np.interp(np.clip(t, 0.0, 1.0), positions, colors[:, c]) for c in range(3)], -1)


def _linear_gradient(rng: np.random.Generator, height: int, width: int) -> np.ndarray:
    y, x = _grid(height, width)
    angle = rng.uniform(0.0, 2.0 * np.pi)
    t = x * np.cos(angle) + y * np.sin(angle)
    t = (t - t.min()) / (t.max() - t.min()) if t.max() > t.min() else np.zeros_like(t)
    return _stops(rng, t)


def _radial_gradient(rng: np.random.Generator, height: int, width: int) -> np.ndarray:
    y, x = _grid(height, width)
    cy, cx = rng.uniform(0.0, 1.0, 2) * (y.max(), x.max())
    radius = rng.uniform(0.3, 1.0)
    return _stops(rng, np.hypot(y - cy, x - cx) / radius)


def _shapes(rng: np.random.Generator, height: int, width: int) -> np.ndarray:
    from skimage.draw import disk, polygon, rectangle

    colors = _colors(rng, 6)
    image = np.broadcast_to(colors[0], (height, width, 3)).copy()
    side = max(height, width)
    for _ in range(int(rng.integers(5, 41))):
        shape = int(rng.integers(3))
        color = colors[rng.integers(1, len(colors))]
        cy, cx = rng.uniform(0, height), rng.uniform(0, width)
        r = rng.uniform(0.03, 0.25) * side
        if shape == 0:
            rr, cc = disk((cy, cx), r, shape=(height, width))
        elif shape == 1:
            h, w = rng.uniform(0.3, 1.0, 2) * r
            rr, cc = rectangle((cy - h, cx - w), (cy + h, cx + w), shape=(height, width))
            rr, cc = rr.astype(np.int64).ravel(), cc.astype(np.int64).ravel()
        else:
            angles = rng.uniform(0.0, 2.0 * np.pi, 3)
            rr, cc = polygon(cy + r * np.sin(angles), cx + r * np.cos(angles), shape=(height, width))
        image[rr, cc] = color
    return image


def _stripes(rng: np.random.Generator, height: int, width: int) -> np.ndarray:
    y, x = _grid(height, width)
    a, b = _colors(rng, 2)
    angle, period = rng.uniform(0.0, np.pi), rng.uniform(0.02, 0.25)
    phase = (x * np.cos(angle) + y * np.sin(angle)) / period
    duty = rng.uniform(0.3, 0.7)
    return _blend((phase % 1.0 >= duty).astype(np.float64), a, b)


def _checker(rng: np.random.Generator, height: int, width: int) -> np.ndarray:
    y, x = _grid(height, width)
    a, b = _colors(rng, 2)
    angle, period = rng.uniform(0.0, np.pi / 2), rng.uniform(0.03, 0.25)
    u = (x * np.cos(angle) + y * np.sin(angle)) / period
    v = (-x * np.sin(angle) + y * np.cos(angle)) / period
    return _blend(((np.floor(u) + np.floor(v)) % 2).astype(np.float64), a, b)


_BUILDERS = {
    "noise": _noise,
    "linear_gradient": _linear_gradient,
    "radial_gradient": _radial_gradient,
    "shapes": _shapes,
    "stripes": _stripes,
    "checker": _checker,
}
