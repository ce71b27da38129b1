"""Per-point RGB-D features (Sec. 4.4.2): a CPU-sized stand-in for FFB6D (He et al., 2021).

FFB6D runs a ResNet-34/PSPNet over RGB and a RandLA-Net over the point cloud, exchanging features
in both directions at every stage. Here, small enough for a CPU:

- `ImageNet`: a CNN over RGB, encoder-decoder: three stride-2 stages (1/2, 1/4, 1/8; the last one
  dilated for a wider receptive field), the 1/8 map upsampled and joined to the 1/4 map. The
  features of a seed point are read from the 1/4 map at the point's pixel by bilinear sampling,
  which is the map upsampled to full resolution and gathered at that pixel, without building it.
  No normalisation layers, so training and evaluation compute the same function.
- `PointNet` over the M seed points of an image (Qi et al., 2017): a shared per-point MLP, a max
  over the points as the global feature, concatenated back, another per-point MLP. Its input per
  point is the position and the colour of the point's pixel, as FFB6D's point branch takes xyz and
  rgb (and normals, left out here). Points are centred on their mean per image (the mean of the M
  seed points, object and background alike) and divided by ``length_scale``: the features see the
  scene's shape, not where it is, and the offsets they predict are translation-invariant.
- Fusion, once, at the end (DenseFusion-style, Wang et al., 2019): image ⊕ point features through a
  per-point MLP, its max over the points concatenated back, one more layer -> (N, M, F).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from baselines.gaml.layers import mlp


def _conv(c_in: int, c_out: int, stride: int = 1, dilation: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(c_in, c_out, 3, stride, padding=dilation, dilation=dilation),
                         nn.ReLU(inplace=True))


class ImageNet(nn.Module):
    """(N, 3, H, W) in [0, 1] -> (N, out_dim, H/4, W/4) feature map."""

    def __init__(self, width: int = 16, out_dim: int = 64) -> None:
        super().__init__()
        c = width
        self.halves = _conv(3, c, stride=2)
        self.quarter = nn.Sequential(_conv(c, 2 * c, stride=2), _conv(2 * c, 2 * c))
        self.eighth = nn.Sequential(_conv(2 * c, 4 * c, stride=2), _conv(4 * c, 4 * c, dilation=2))
        self.join = nn.Sequential(nn.Conv2d(6 * c, out_dim, 1), nn.ReLU(inplace=True))
        self.out_dim = out_dim

    def forward(self, rgb: torch.Tensor) -> torch.Tensor:
        quarter = self.quarter(self.halves(rgb))
        eighth = self.eighth(quarter)
        up = F.interpolate(eighth, size=quarter.shape[-2:], mode="bilinear", align_corners=False)
        return self.join(torch.cat([quarter, up], 1))


def sample_at_pixels(fmap: torch.Tensor, pixels: torch.Tensor, height: int, width: int) -> torch.Tensor:
    """Features (N, C, h, w) of an image of H x W pixels, read at flat pixel indices (N, M) -> (N, M, C).

    Bilinear in the map's own coordinates, pixel centres aligned (align_corners=False), so a map at
    any fraction of the image resolution is read at the right place.
    """
    dtype = torch.promote_types(fmap.dtype, torch.float32)  # a bfloat16 map still reads at exact pixels
    u = (pixels % width).to(dtype)
    v = torch.div(pixels, width, rounding_mode="floor").to(dtype)
    grid = torch.stack([(u + 0.5) / width * 2 - 1, (v + 0.5) / height * 2 - 1], -1)  # (N, M, 2)
    out = F.grid_sample(fmap, grid[:, None], mode="bilinear", padding_mode="border", align_corners=False)
    return out[:, :, 0].transpose(1, 2)


class PointNet(nn.Module):
    """Per-point inputs (N, M, in_dim) -> (N, M, out_dim): per-point MLP ⊕ its max over the points."""

    def __init__(self, in_dim: int = 6, width: int = 64, out_dim: int = 64) -> None:
        super().__init__()
        self.local = mlp([in_dim, width, width], out_relu=True)
        self.joint = mlp([2 * width, out_dim], out_relu=True)

    def forward(self, points: torch.Tensor) -> torch.Tensor:
        local = self.local(points)
        glob = local.amax(1, keepdim=True).expand_as(local)
        return self.joint(torch.cat([local, glob], -1))


class RGBDExtractor(nn.Module):
    """RGB images, seed points and their pixels -> per-point features (N, M, feature_dim)."""

    def __init__(self, feature_dim: int = 64, width: int = 16, point_width: int = 64,
                 length_scale: float = 0.1) -> None:
        super().__init__()
        # channels-last convolutions are about 1.6x faster on a CPU (oneDNN's native layout)
        self.image = ImageNet(width, feature_dim).to(memory_format=torch.channels_last)
        self.points = PointNet(6, point_width, feature_dim)  # xyz, rgb
        self.fuse = mlp([2 * feature_dim, feature_dim, feature_dim], out_relu=True)
        self.out = mlp([2 * feature_dim, feature_dim], out_relu=True)
        self.length_scale = length_scale
        self.dim = feature_dim

    def forward(self, rgb: torch.Tensor, points: torch.Tensor, pixels: torch.Tensor) -> torch.Tensor:
        """(N, 3, H, W), (N, M, 3) metres, (N, M) flat pixel indices -> (N, M, F)."""
        height, width = rgb.shape[-2:]
        fmap = self.image(rgb.contiguous(memory_format=torch.channels_last))
        appearance = sample_at_pixels(fmap, pixels, height, width)
        centred = (points - points.mean(1, keepdim=True)) / self.length_scale
        colour = rgb.flatten(2).gather(2, pixels[:, None].expand(-1, 3, -1)).transpose(1, 2)  # (N, M, 3)
        geometry = self.points(torch.cat([centred, colour], -1))
        fused = self.fuse(torch.cat([appearance, geometry], -1))
        glob = fused.amax(1, keepdim=True).expand_as(fused)
        return self.out(torch.cat([fused, glob], -1))

    def sets(self, rgb: torch.Tensor, points: torch.Tensor, pixels: torch.Tensor) -> torch.Tensor:
        """The same over sets of images: (B, N, 3, H, W), (B, N, M, 3), (B, N, M) -> (B, N, M, F)."""
        b, n = rgb.shape[:2]
        out = self(rgb.flatten(0, 1), points.flatten(0, 1), pixels.flatten(0, 1))
        return out.unflatten(0, (b, n))
