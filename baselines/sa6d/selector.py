"""Crops and the Gen6D-like viewpoint selector and whole-image detector (Liu et al., 2022), without
their learnt networks: appearance is compared by normalised cross-correlation of RGB crops.

A crop is the square of side s = d f / t_z pixels around the projected centre of a translation t,
resized to ``CROP`` pixels (an object of diameter d spans it at any distance); with depth (SA6D's
selector) it has a fourth channel, the depth relative to the centre's in diameters, so that the
selector sees the shape as well as the colours. The selector compares
the query's crop with every reference's crop turned by ``ROTATIONS`` in-plane angles and returns the
best reference and angle: the initial rotation is that reference's, turned about the optical axis
(Gen6D's selector also estimates the in-plane angle). The detector slides every reference crop over
the query image at ``SCALES`` crop sizes (OpenCV template matching) and returns the best centre and
size: with the diameter, the translation (t_z = d f / s), as Gen6D's detector gives the ROI.

Image operations are torch's (a baseline loads no image-format library): `_warp` samples an affine
map bilinearly with zeros outside (OpenCV's ``warpAffine`` convention, pixel i's centre at i),
`_resize` averages areas when shrinking, and `_match` is the normalised cross-correlation of
OpenCV's ``TM_CCOEFF_NORMED`` (zero-mean per channel, summed over the channels) by convolutions.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

CROP = 32  # pixels of a resized crop
ROTATIONS = 8  # in-plane angles the selector tries (every 45 degrees)
SCALES = 10  # crop sizes the detector tries, geometric from 1/8 of the image's shorter side to all of it
DETECTOR_REFERENCES = 8  # reference crops the detector slides (evenly over the references)


def crop_box(K: np.ndarray, t: np.ndarray, diameter: float) -> tuple[float, float, float]:
    """(u, v, s): the projected centre of ``t`` and the side s = d f / t_z, pixels."""
    u, v, w = K @ t
    return u / w, v / w, diameter * K[0, 0] / max(t[2], 1e-6)


def _channels(image: np.ndarray) -> torch.Tensor:
    """(H, W) or (H, W, C) -> (1, C, H, W) float64."""
    x = torch.from_numpy(np.ascontiguousarray(image, dtype=np.float64))
    return x[None, None] if x.ndim == 2 else x.permute(2, 0, 1)[None]


def _image(x: torch.Tensor, like: np.ndarray) -> np.ndarray:
    """(1, C, H, W) -> the layout of ``like``, float32."""
    x = x[0, 0] if like.ndim == 2 else x[0].permute(1, 2, 0)
    return x.numpy().astype(np.float32)


def _warp(image: np.ndarray, affine: np.ndarray, size: int) -> np.ndarray:
    """(size, size[, C]) float32: output pixel (x, y) reads ``image`` at A^-1 (x, y) for the 2 x 3
    affine map A, bilinearly, zeros outside."""
    h, w = image.shape[:2]
    inverse = np.linalg.inv(np.vstack([affine, [0.0, 0.0, 1.0]]))[:2]
    ys, xs = np.mgrid[0:size, 0:size]
    x, y = inverse @ np.stack([xs.ravel(), ys.ravel(), np.ones(size * size)])
    grid = np.stack([2 * x / max(w - 1, 1) - 1, 2 * y / max(h - 1, 1) - 1], -1).reshape(1, size, size, 2)
    out = F.grid_sample(_channels(image), torch.from_numpy(grid), mode="bilinear", padding_mode="zeros",
                        align_corners=True)  # -1 and 1: the centres of the first and last pixels
    return _image(out, image)


def _resize(image: np.ndarray, width: int, height: int) -> np.ndarray:
    """(height, width[, C]) float32: areas averaged when shrinking, bilinear when growing."""
    x = _channels(image)
    shrink = width < image.shape[1] or height < image.shape[0]
    out = (F.interpolate(x, size=(height, width), mode="area") if shrink
           else F.interpolate(x, size=(height, width), mode="bilinear", align_corners=False))
    return _image(out, image)


def _window_sums(x: torch.Tensor, h: int, w: int) -> torch.Tensor:
    """(C, H - h + 1, W - w + 1) sums of x (C, H, W) over every h x w window, by an integral image."""
    integral = F.pad(x.cumsum(1).cumsum(2), (1, 0, 1, 0))
    return integral[:, h:, w:] - integral[:, :-h, w:] - integral[:, h:, :-w] + integral[:, :-h, :-w]


def _match(image: np.ndarray, templates: np.ndarray) -> np.ndarray:
    """(N, H - h + 1, W - w + 1) normalised cross-correlation of each template (N, h, w, C) at every
    position of ``image`` (H, W, C): sum(T' I') / sqrt(sum T'^2 sum I'^2), T' and I' zero-mean per
    channel over the window, the sums over the window and the channels; 0 where the window is flat.
    One convolution for all templates (float32); the window statistics from integral images (float64)."""
    x = _channels(image)[0]  # (C, H, W) float64
    t = torch.from_numpy(np.ascontiguousarray(templates, dtype=np.float32)).permute(0, 3, 1, 2)
    n, h, w = t.shape[0], t.shape[2], t.shape[3]
    t = t - t.mean((2, 3), keepdim=True)
    product = F.conv2d(x[None].float(), t)[0].double()  # sum T' I = sum T' I', as T' sums to 0 per channel
    sums, squares = _window_sums(x, h, w), _window_sums(x * x, h, w)
    variance = (squares - sums * sums / (h * w)).sum(0).clamp(min=0)  # (H', W')
    denominator = torch.sqrt(variance[None] * (t.double() ** 2).sum((1, 2, 3)).view(n, 1, 1))
    return torch.where(denominator > 1e-6, product / denominator.clamp(min=1e-6), 0.0).numpy()


def crop(image: np.ndarray, u: float, v: float, s: float, size: int = CROP) -> np.ndarray:
    """The s x s square around (u, v) resized to size x size, float32 (outside the image: zeros)."""
    scale = size / max(s, 1e-6)
    return _warp(image, np.array([[scale, 0, size / 2 - scale * u], [0, scale, size / 2 - scale * v]]), size)


def reference_crops(images: np.ndarray, Ks: np.ndarray, ts: np.ndarray, diameter: float) -> np.ndarray:
    """(M, CROP, CROP, 3): each reference cropped around its object's projected centre."""
    return np.stack([crop(im, *crop_box(k, t, diameter)) for im, k, t in zip(images, Ks, ts, strict=True)])


def view_crop(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, t: np.ndarray, diameter: float
              ) -> np.ndarray:
    """(CROP, CROP, 4) float32: the RGB crop (in [0, 1]) of `crop_box` and the depth relative to the
    centre's, in diameters, clipped to [-1, 1] (0 where no depth): appearance and shape."""
    u, v, s = crop_box(K, t, diameter)
    colour = crop(rgb, u, v, s).astype(np.float32) / 255
    z = crop(depth.astype(np.float32), u, v, s)
    relative = np.where(z > 0, np.clip((z - t[2]) / diameter, -1, 1), 0).astype(np.float32)
    return np.concatenate([colour, relative[..., None]], -1)


def _normalised(patches: np.ndarray) -> np.ndarray:
    """(N, CROP^2 * C) descriptors: zero mean and unit norm per image, the colour and the depth channel
    (where there is one) each normalised alone and weighted alike."""
    parts = [patches[..., :3]] + ([patches[..., 3:]] if patches.shape[-1] > 3 else [])
    out = []
    for part in parts:
        x = part.reshape(len(part), -1).astype(np.float64)
        x = x - x.mean(1, keepdims=True)
        out.append(x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-9) / np.sqrt(len(parts)))
    return np.concatenate(out, 1)


def rotate_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def reference_bank(crops: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(M * ROTATIONS, CROP^2 * C) normalised descriptors of the reference crops (M, CROP, CROP, C)
    turned by each angle, and the (M * ROTATIONS,) angle (degrees, counter-clockwise on screen)."""
    angles = np.arange(ROTATIONS) * 360.0 / ROTATIONS
    turned = [_warp(c, _turn(a, (CROP - 1) / 2), CROP) for c in crops for a in angles]
    return _normalised(np.stack(turned)), np.tile(angles, len(crops))


def _turn(degrees: float, centre: float) -> np.ndarray:
    """The 2 x 3 map turning an image by ``degrees`` counter-clockwise on screen (y down) about
    (centre, centre), as OpenCV's ``getRotationMatrix2D``."""
    a, b = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return np.array([[a, b, (1 - a) * centre - b * centre], [-b, a, b * centre + (1 - a) * centre]])


def select(query_crop: np.ndarray, bank: tuple[np.ndarray, np.ndarray], ref_R: np.ndarray,
           count: int = 1) -> np.ndarray:
    """The initial rotations, (count, 3, 3): the ``count`` most similar (reference, angle) pairs of
    ``bank``, best first. A reference turned on screen by an angle a (counter-clockwise, y down) is
    the object turned about the camera's z axis by -a, so R = Rz(-a) R_ref."""
    descriptors, angles = bank
    score = descriptors @ _normalised(query_crop[None])[0]
    best = np.argsort(-score, kind="stable")[:count]
    return np.stack([rotate_z(-np.radians(angles[b])) @ ref_R[b // ROTATIONS] for b in best])


def detect(image: np.ndarray, ref_crops: np.ndarray) -> tuple[float, float, float]:
    """(u, v, s) of the best match of any reference crop (M, CROP, CROP, 3) over ``image`` at
    ``SCALES`` crop sizes (normalised cross-correlation)."""
    h, w = image.shape[:2]
    image = image.astype(np.float32)
    count = min(DETECTOR_REFERENCES, len(ref_crops))
    picks = ref_crops[np.linspace(0, len(ref_crops) - 1, count).astype(int)]
    best = (-np.inf, w / 2, h / 2, min(h, w) / 2)
    for s in np.geomspace(min(h, w) / 8, min(h, w), SCALES):
        scale = CROP / s
        small = _resize(image, max(CROP, round(w * scale)), max(CROP, round(h * scale)))
        response = _match(small, picks)  # (templates, y, x)
        best_at = int(np.argmax(response))
        _, y, x = np.unravel_index(best_at, response.shape)
        top = response.flat[best_at]
        if top > best[0]:
            best = (top, (x + CROP / 2) / scale, (y + CROP / 2) / scale, s)
    return best[1], best[2], best[3]


def translation_from_box(K: np.ndarray, u: float, v: float, s: float, diameter: float) -> np.ndarray:
    """The translation whose crop (`crop_box`) is (u, v, s) for an object of ``diameter``."""
    z = diameter * K[0, 0] / max(s, 1e-6)
    return np.array([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z])
