"""Data augmentation (DA) of the thesis' chapter 3, batched in torch (Sec. 3.3.3 and 3.4).

`DataAugmentation` maps a batch of images (N, C, H, W) in [0, 1] and a ``torch.Generator`` to
augmented images and the map each image's pixels went through (`PointMap`), so that labels that
are image positions can follow their image. Same generator state, same output. Every augmenter is
applied to an image with probability ``probability``, independently per image and augmenter, in
this order:

- CropAndPad (``crop_and_pad``): each side padded by [0, 5 %] of the image side, drawn
  independently, then the image resized back to its size; the new pixels are one random grey
  value per image, or (half of the images) the nearest edge pixel.
- Affine (``affine``): x and y scaled by independent factors in [0.8, 1.2] about the image centre and
  translated by [-10 %, 10 %] of the width and height; new pixels are one random grey value per
  image; bilinear.
- GammaContrast x ** g, g in [0.5, 2.0]; AddToBrightness: + [-30, 30] / 255 on every channel
  (adding to the luma of YCrCb adds to R, G and B alike), clipped to [0, 1]; AverageBlur with a
  k x k box, k in {1, 2, 3} (``photometric``, ShapeNet2D only in the thesis).
- Dropout (``dropout``): half of the images get pixel dropout (each pixel, all channels, zeroed with a
  probability in [1 %, 10 %]), the other half coarse dropout: the same fraction of cells of a grid
  whose side is [2 %, 25 %] of the image side (at least 3 cells; imgaug's ``size_percent``), so
  dropped patches are 4-50 % of the side at 128 px.

Choices the thesis leaves open, and why: the probability 1/2 per augmenter is the authors' code's
(``iaa.Sometimes(0.5)`` around each augmenter); their code draws the order at random per batch,
here it is fixed (geometry first, so a dropped pixel stays dropped); their Affine and CropAndPad
also draw the fill mode among constant, edge, reflect, symmetric and wrap, and their coarse
dropout uses [0, 5 %] of the cells, and their pose augmenters add gamma and blur beyond ShapeNet2D;
in each case we follow the thesis' text (random value; random value or edge; 1-10 % of the image
dropped either way; photometric augmenters on ShapeNet2D only).

Geometric labels: a position label (Distractor's object centre, pixels ``(u, v)`` with the centre
of pixel ``i`` at ``i``) must move with its image, and `PointMap.apply` moves it. The thesis' own
code applied Affine to Distractor images and left the centres unchanged (label noise of up to
+-13 px); here Distractor keeps Affine and Dropout, as the thesis says, but its labels follow the
transform, so an augmented sample stays a correct sample. Rotation labels are unchanged by these
scalings and translations of the image plane.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F

SCALE = (0.8, 1.2)
TRANSLATE = 0.1  # of the width / height, either way
PAD = 0.05  # of the side, per side
GAMMA = (0.5, 2.0)
BRIGHTNESS = 30.0 / 255.0
BLUR = (1, 3)
DROP = (0.01, 0.1)  # fraction of pixels, or of coarse cells
COARSE = (0.02, 0.25)  # coarse grid side, of the image side


@dataclass(frozen=True)
class PointMap:
    """Per image, x_out = scale * x_in + shift in normalised coordinates ([-1, 1] edge to edge)."""

    scale: torch.Tensor  # (N, 2), x then y
    shift: torch.Tensor  # (N, 2)

    @staticmethod
    def identity(n: int) -> PointMap:
        return PointMap(torch.ones(n, 2), torch.zeros(n, 2))

    def then(self, scale: torch.Tensor, shift: torch.Tensor) -> PointMap:
        """This map followed by x -> scale * x + shift."""
        return PointMap(self.scale * scale, self.shift * scale + shift)

    def apply(self, points: torch.Tensor, width: int, height: int) -> torch.Tensor:
        """(N, ..., 2) pixel positions (u, v), pixel i centred at i, through each image's map."""
        size = torch.tensor([width, height], dtype=points.dtype)
        shape = (points.shape[0],) + (1,) * (points.dim() - 2) + (2,)
        scale, shift = self.scale.to(points.dtype).view(shape), self.shift.to(points.dtype).view(shape)
        normalised = (2 * points + 1) / size - 1
        return ((scale * normalised + shift + 1) * size - 1) / 2


def _uniform(generator: torch.Generator, n: int, low: float, high: float, *shape: int) -> torch.Tensor:
    return low + (high - low) * torch.rand(n, *shape, generator=generator)


def warp(images: torch.Tensor, scale: torch.Tensor, shift: torch.Tensor, fill: torch.Tensor,
         edge: torch.Tensor) -> torch.Tensor:
    """Images moved by x_out = scale * x_in + shift (normalised coordinates), bilinear; pixels from
    outside the source take ``fill`` (N,), or the nearest edge pixel where ``edge`` (N,) is true."""
    n, _, h, w = images.shape
    theta = torch.zeros(n, 2, 3, dtype=images.dtype)
    theta[:, 0, 0], theta[:, 1, 1] = 1 / scale[:, 0], 1 / scale[:, 1]
    theta[:, :, 2] = -shift / scale
    grid = F.affine_grid(theta, list(images.shape), align_corners=False)
    out = F.grid_sample(images, grid, mode="bilinear", padding_mode="border", align_corners=False)
    # the map is separable: a pixel's source is inside iff its column's and its row's are
    cols = ((2 * torch.arange(w, dtype=images.dtype) + 1) / w - 1 - shift[:, :1]) / scale[:, :1]
    rows = ((2 * torch.arange(h, dtype=images.dtype) + 1) / h - 1 - shift[:, 1:]) / scale[:, 1:]
    inside = (rows.abs() <= 1)[:, :, None] & (cols.abs() <= 1)[:, None, :]
    keep = (inside | edge.view(n, 1, 1))[:, None]
    return torch.where(keep, out, fill.to(images.dtype).view(n, 1, 1, 1))


def _box_blur(images: torch.Tensor, k: int) -> torch.Tensor:
    """k x k mean (OpenCV's blur anchor: the window covers k // 2 pixels before, the rest after)."""
    padded = F.pad(images, (k // 2, (k - 1) // 2, k // 2, (k - 1) // 2), mode="replicate")
    return F.avg_pool2d(padded, k, stride=1)


@dataclass(frozen=True)
class DataAugmentation:
    """The DA pipeline of one dataset (see the module docstring)."""

    crop_and_pad: bool = True  # pose regression sets, not Distractor
    photometric: bool = False  # gamma contrast, brightness and blur (ShapeNet2D)
    affine: bool = True  # the switches of the thesis' Table 3.7 ablation
    dropout: bool = True
    probability: float = 0.5

    def __call__(self, images: torch.Tensor, generator: torch.Generator) -> tuple[torch.Tensor, PointMap]:
        if images.dim() != 4:
            raise ValueError(f"images must be (N, C, H, W), got {tuple(images.shape)}")
        n = images.shape[0]
        g = generator
        maps = PointMap.identity(n)
        out = images
        if self.crop_and_pad:
            chosen = torch.rand(n, generator=g) < self.probability
            pads = _uniform(g, n, 0.0, PAD, 4)  # left, right, top, bottom
            fill, edge = torch.rand(n, generator=g), torch.rand(n, generator=g) < 0.5
            a = 1 + pads[:, 0::2] + pads[:, 1::2]  # padded side / side, (x, y)
            b = pads[:, 1::2] - pads[:, 0::2]
            scale, shift = _select(chosen, 1 / a, -b / a)
            out = _apply_warp(out, chosen, scale, shift, fill, edge)
            maps = maps.then(scale, shift)
        if self.affine:
            chosen = torch.rand(n, generator=g) < self.probability
            factors = _uniform(g, n, *SCALE, 2)
            moves = _uniform(g, n, -TRANSLATE, TRANSLATE, 2) * 2  # normalised units: the side is 2
            fill = torch.rand(n, generator=g)
            scale, shift = _select(chosen, factors, moves)
            out = _apply_warp(out, chosen, scale, shift, fill, torch.zeros(n, dtype=torch.bool))
            maps = maps.then(scale, shift)
        if self.photometric:
            out = self._photometric(out, g)
        return (self._dropout(out, g) if self.dropout else out), maps

    def _photometric(self, images: torch.Tensor, g: torch.Generator) -> torch.Tensor:
        n = images.shape[0]
        view = (n, 1, 1, 1)
        gamma_on = torch.rand(n, generator=g) < self.probability
        gamma = _uniform(g, n, *GAMMA)
        bright_on = torch.rand(n, generator=g) < self.probability
        bright = _uniform(g, n, -BRIGHTNESS, BRIGHTNESS)
        blur_on = torch.rand(n, generator=g) < self.probability
        k = torch.randint(BLUR[0], BLUR[1] + 1, (n,), generator=g)
        out = torch.where(gamma_on.view(view), images.clamp_min(0) ** gamma.view(view), images)
        out = torch.where(bright_on.view(view), (out + bright.view(view)).clamp(0, 1), out)
        for size in range(2, BLUR[1] + 1):
            rows = torch.nonzero(blur_on & (k == size)).flatten()
            if len(rows):
                out = out.index_copy(0, rows, _box_blur(out[rows], size))
        return out

    def _dropout(self, images: torch.Tensor, g: torch.Generator) -> torch.Tensor:
        n, _, h, w = images.shape
        chosen = torch.rand(n, generator=g) < self.probability
        coarse = torch.rand(n, generator=g) < 0.5
        rate = _uniform(g, n, *DROP)
        grid = _uniform(g, n, *COARSE)
        fine_mask = torch.rand(n, 1, h, w, generator=g) < rate.view(n, 1, 1, 1)
        # coarse: a (gh, gw) grid of cells per image (its top-left part of one draw), upsampled nearest
        gh = (grid * h).round().clamp_min(3).long()
        gw = (grid * w).round().clamp_min(3).long()
        cells = torch.rand(n, int(gh.max()), int(gw.max()), generator=g) < rate.view(n, 1, 1)
        cy = (torch.arange(h)[None, :] * gh[:, None]) // h  # nearest: source cell floor(y * gh / h)
        cx = (torch.arange(w)[None, :] * gw[:, None]) // w
        coarse_mask = cells[torch.arange(n)[:, None, None], cy[:, :, None], cx[:, None, :]][:, None]
        mask = torch.where(coarse.view(n, 1, 1, 1), coarse_mask, fine_mask) & chosen.view(n, 1, 1, 1)
        return images.masked_fill(mask, 0.0)


def _select(chosen: torch.Tensor, scale: torch.Tensor,
            shift: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The identity map for the images not chosen."""
    on = chosen[:, None]
    return torch.where(on, scale, torch.ones_like(scale)), torch.where(on, shift, torch.zeros_like(shift))


def _apply_warp(images: torch.Tensor, chosen: torch.Tensor, scale: torch.Tensor, shift: torch.Tensor,
                fill: torch.Tensor, edge: torch.Tensor) -> torch.Tensor:
    rows = torch.nonzero(chosen).flatten()
    if not len(rows):
        return images
    return images.index_copy(0, rows, warp(images[rows], scale[rows], shift[rows], fill[rows], edge[rows]))
