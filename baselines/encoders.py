"""Image encoders shared by the baselines.

`ConvEncoder` is the small CNN of the thesis' chapter 3 in spirit (a stack of conv, batch-norm
free, ReLU, stride-2 blocks, then a linear layer): small enough to train on a CPU at 64-128 px.
Its last feature map is average-pooled to a ``pool`` x ``pool`` grid before the linear layer: 2 (the
default) keeps little of where things are, which suits the pose sets; a finer grid keeps the
positions a Distractor target needs (8: the whole 8 x 8 map of a 128 px image; a grid finer than
the map repeats its cells).
Keep it functional-friendly (no batch-norm running statistics), so MAML can call it through
``torch.func.functional_call``.
"""

from __future__ import annotations

import torch
from torch import nn


class ConvEncoder(nn.Module):
    """(N, C, H, W) images in [0, 1] -> (N, dim) features."""

    def __init__(self, in_channels: int, dim: int = 128, width: int = 32, blocks: int = 4,
                 pool: int = 2) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        channels = in_channels
        for i in range(blocks):
            out = width * min(2**i, 4)
            layers += [nn.Conv2d(channels, out, 3, stride=2, padding=1), nn.ReLU(inplace=True)]
            channels = out
        self.features = nn.Sequential(*layers)
        if pool < 1:
            raise ValueError(f"pool must be >= 1, got {pool}")
        self.pool = nn.AdaptiveAvgPool2d(pool)
        self.head = nn.Linear(channels * pool * pool, dim)
        self.dim = dim

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        return self.head(self.pool(self.features(images)).flatten(1))

