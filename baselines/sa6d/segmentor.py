"""The base segmentor: a UCN-like network (Xiang et al., 2020, coarse stage only) from RGB-D to
unit-length per-pixel embeddings, and UCN's metric loss.

UCN fuses two ResNet-34 U-Nets (RGB and depth) into 64-d embeddings at 640x480. On a CPU this is a
small U-Net instead: RGB and camera-frame XYZ stacked (6 channels) resized by ``scale`` (default
0.5: 128x96 for MCMS small's 256x192), ``width`` channels at that resolution, 2x at 1/2 and 1/4,
skip connections, ``dim``-d embeddings (defaults: 16 and 16), resized back to the input's pixels.

Loss (UCN's Eq. 2-3, cosine distance d(a, b) = (1 - a.b) / 2): each instance of a label map (the
background included) pulls its pixels to its normalised mean mu_c, penalising d(mu_c, x) above
``alpha``; the means of two instances of an image are pushed apart until d(mu_c, mu_c') >= ``delta``.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn


def _block(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1), nn.GroupNorm(1, cout), nn.ReLU(inplace=True),
                         nn.Conv2d(cout, cout, 3, 1, 1), nn.GroupNorm(1, cout), nn.ReLU(inplace=True))


class UCNSegmentor(nn.Module):
    """(B, 3, H, W) RGB in [0, 1] and (B, 3, H, W) XYZ in metres -> (B, dim, H, W) unit embeddings."""

    def __init__(self, width: int = 16, dim: int = 16, scale: float = 1.0) -> None:
        super().__init__()
        self.scale = scale
        self.down0 = _block(6, width)
        self.down1 = _block(width, 2 * width, 2)
        self.down2 = _block(2 * width, 2 * width, 2)
        self.up1 = _block(4 * width, 2 * width)
        self.up0 = _block(3 * width, width)
        self.head = nn.Conv2d(width, dim, 1)

    def features(self, rgb: Tensor, xyz: Tensor) -> Tensor:
        """The decoder's last features (B, width, h, w), before the embedding head."""
        # XYZ centred per image on its valid points' mean: the embeddings see shape, not where it is
        valid = (xyz[:, 2:3] > 0).float()
        mean = (xyz * valid).sum((2, 3), keepdim=True) / valid.sum((2, 3), keepdim=True).clamp(min=1)
        x = torch.cat([rgb - 0.5, (xyz - mean) * valid * 5.0], 1)
        if self.scale != 1.0:
            x = F.interpolate(x, scale_factor=self.scale, mode="bilinear", align_corners=False,
                              antialias=True)
        f0 = self.down0(x)
        f1 = self.down1(f0)
        f2 = self.down2(f1)
        u1 = self.up1(torch.cat([F.interpolate(f2, size=f1.shape[-2:], mode="bilinear",
                                               align_corners=False), f1], 1))
        return self.up0(torch.cat([F.interpolate(u1, size=f0.shape[-2:], mode="bilinear",
                                                 align_corners=False), f0], 1))

    def embed(self, features: Tensor, size: tuple[int, int] | None = None) -> Tensor:
        """`features` -> (B, dim, *size) unit embeddings (None: at the features' own resolution)."""
        out = self.head(features)
        if size is not None and out.shape[-2:] != size:
            out = F.interpolate(out, size=size, mode="bilinear", align_corners=False)
        return F.normalize(out, dim=1)

    def forward(self, rgb: Tensor, xyz: Tensor) -> Tensor:
        return self.embed(self.features(rgb, xyz), tuple(rgb.shape[-2:]))


def ucn_loss(embeddings: Tensor, labels: Tensor, valid: Tensor, alpha: float = 0.02,
             delta: float = 0.5) -> tuple[Tensor, Tensor]:
    """(intra-cluster, inter-cluster) loss of (B, D, H, W) unit embeddings against (B, H, W) label
    maps over the ``valid`` pixels, each averaged over the images."""
    intra, inter = [], []
    for e, lab, ok in zip(embeddings, labels, valid, strict=True):
        x = e.flatten(1).T[ok.flatten()]  # (N, D)
        y = lab.flatten()[ok.flatten()]
        ids, y = torch.unique(y, return_inverse=True)
        c = len(ids)
        sums = torch.zeros(c, x.shape[1], dtype=x.dtype, device=x.device).index_add_(0, y, x)
        counts = torch.bincount(y, minlength=c).clamp(min=1).to(x.dtype)
        mu = F.normalize(sums, dim=1)
        d = (1 - (x * mu[y]).sum(1)) / 2
        per_pixel = torch.where(d >= alpha, d, torch.zeros_like(d)) ** 2
        intra.append((torch.zeros(c, dtype=x.dtype, device=x.device).index_add_(0, y, per_pixel)
                      / counts).mean())
        if c > 1:
            dm = (1 - mu @ mu.T) / 2
            pairs = torch.triu_indices(c, c, 1, device=x.device)
            inter.append((F.relu(delta - dm[pairs[0], pairs[1]]) ** 2).mean())
    zero = embeddings.sum() * 0
    return (torch.stack(intra).mean() if intra else zero, torch.stack(inter).mean() if inter else zero)
