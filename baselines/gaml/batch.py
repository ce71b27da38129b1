"""The input of the pose methods: a batch of B tasks, one queried object each.

K context and T target RGB-D images per task, M seed points per image (points back-projected from
depth at sampled pixels, camera frame, metres). The target labels (``target_seg``,
``target_offsets``, ``target_R``, ``target_t``) are for training losses and diagnostics; no
``predict`` reads them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import torch
from torch import Tensor

KEYPOINTS = 9  # 8 farthest-point samples + the centre (Sec. 4.5.3)


@dataclass
class PoseBatch:
    context_rgb: Tensor  # (B, K, 3, H, W) float32 in [0, 1]
    context_points: Tensor  # (B, K, M, 3) float32, camera frame, metres
    context_pixels: Tensor  # (B, K, M) int64, flat pixel index v * W + u of each point
    context_seg: Tensor  # (B, K, M) float32 in {0, 1}: the point lies on the queried object
    context_offsets: Tensor  # (B, K, M, 9, 3) float32: keypoint u (camera frame) minus the point
    target_rgb: Tensor  # (B, T, 3, H, W)
    target_points: Tensor  # (B, T, M, 3)
    target_pixels: Tensor  # (B, T, M)
    target_seg: Tensor  # (B, T, M) ground truth, training only
    target_offsets: Tensor  # (B, T, M, 9, 3) ground truth, training only
    keypoints: Tensor  # (B, 9, 3) canonical keypoints of the queried object, object frame, metres
    target_R: Tensor  # (B, T, 3, 3) object-to-camera rotation, training diagnostics only
    target_t: Tensor  # (B, T, 3)

    def __post_init__(self) -> None:
        b, k, m = self.context_points.shape[:3]
        t = self.target_points.shape[1]
        h, w = self.context_rgb.shape[-2:]
        expected = {
            "context_rgb": (b, k, 3, h, w), "context_points": (b, k, m, 3), "context_pixels": (b, k, m),
            "context_seg": (b, k, m), "context_offsets": (b, k, m, KEYPOINTS, 3),
            "target_rgb": (b, t, 3, h, w), "target_points": (b, t, m, 3), "target_pixels": (b, t, m),
            "target_seg": (b, t, m), "target_offsets": (b, t, m, KEYPOINTS, 3),
            "keypoints": (b, KEYPOINTS, 3), "target_R": (b, t, 3, 3), "target_t": (b, t, 3),
        }
        for name, shape in expected.items():
            if tuple(getattr(self, name).shape) != shape:
                raise ValueError(f"PoseBatch.{name} has shape {tuple(getattr(self, name).shape)}, "
                                 f"expected {shape} (B={b}, K={k}, T={t}, M={m}, H={h}, W={w})")

    def to(self, device: torch.device | str) -> PoseBatch:
        return PoseBatch(**{f.name: getattr(self, f.name).to(device) for f in fields(self)})
