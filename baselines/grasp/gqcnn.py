"""A GQ-CNN-style grasp-quality network (DexNet 2.0, Mahler et al. 2017), sized for a CPU.

The depth crop (32x32, rotated to the grasp axis) goes through three convolutions; the grasp depth z
through a fully connected layer; the two are joined by a fully connected layer. The inputs are made
relative to the grasp, so that no camera constant is needed: the crop as depth minus z (what lies
above and below the fingertips) and z as the fingertips' height above the farthest point of the
crop (the table), both in units of 5 cm.

Layers (the thesis gives none; DexNet 2.0's are 4 convolutions of 64 filters and 1024-wide fully
connected layers, for 96x96 crops on a GPU): conv 5x5 ``width`` -> max-pool 2 -> conv 3x3 2x``width``
-> max-pool 2 -> conv 3x3 2x``width`` -> max-pool 2 (4x4 left) -> fc ``hidden``; z: fc 16; joined:
fc ``hidden``. ``width`` 16 and ``hidden`` 128: about 0.1 M parameters.
"""

from __future__ import annotations

import torch
from torch import nn

SCALE = 0.05  # metres: the unit of the normalised depths
Z_FEATURES = 16


def grasp_inputs(depth: torch.Tensor, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(N, 1, H, W) crops and (N, 1) grasp depths -> the normalised crop and fingertip height."""
    image = (depth - z[:, :, None, None]) / SCALE
    table = depth.flatten(1).amax(1, keepdim=True)
    return image, (table - z) / SCALE


class GQCNN(nn.Module):
    """(N, 1, H, W) depth crops and (N, 1) grasp depths -> (N, hidden) grasp features."""

    def __init__(self, width: int = 16, hidden: int = 128, crop: int = 32) -> None:
        super().__init__()
        self.conv = nn.Sequential(
            nn.Conv2d(1, width, 5, padding=2), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(width, 2 * width, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(2 * width, 2 * width, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Flatten(), nn.Linear(2 * width * (crop // 8) ** 2, hidden), nn.ReLU())
        self.z = nn.Sequential(nn.Linear(1, Z_FEATURES), nn.ReLU())
        self.joint = nn.Sequential(nn.Linear(hidden + Z_FEATURES, hidden), nn.ReLU())

    def forward(self, depth: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        image, height = grasp_inputs(depth, z)
        return self.joint(torch.cat([self.conv(image), self.z(height)], -1))


class QualityNetwork(nn.Module):
    """The GQ-CNN with its quality head: (N, 1, H, W), (N, 1) -> (N, 1) logits."""

    def __init__(self, width: int = 16, hidden: int = 128, crop: int = 32) -> None:
        super().__init__()
        self.features = GQCNN(width, hidden, crop)
        self.head = nn.Linear(hidden, 1)

    def forward(self, depth: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        return self.head(self.features(depth, z))


def flat(t: torch.Tensor) -> torch.Tensor:
    """(B, N, ...) -> (B * N, ...)."""
    return t.flatten(0, 1)
