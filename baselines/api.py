"""The protocol every baseline implements, and the batch types of every task kind: tensors in,
tensors out.

A method is built from a `TaskSpec` (input shape and label layout), its hyperparameters and a
seed; the runner calls ``train_step`` on training batches, ``predict`` on evaluation batches and
``state_dict`` / ``load_state_dict`` to checkpoint. The optional hooks the analyses use
(``predict_context_sizes``, ``task_representation``, ``predict_with_offset_error``) are declared on
`Method` with a default that every method has. Nothing here knows about files or datasets.

Batch types, one per task kind: `Batch` (image regression: images and label vectors) and
`PoseBatch` (6D pose: RGB-D images as seed points with keypoint offsets).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, ClassVar

import torch
from torch import Tensor

LABEL_KINDS = ("vector", "angle", "quaternion", "binary")


@dataclass
class Batch:
    """A batch of B tasks, each with K context and T target samples."""

    context_x: torch.Tensor  # (B, K, C, H, W) float32 in [0, 1]
    context_y: torch.Tensor  # (B, K, D)
    target_x: torch.Tensor  # (B, T, C, H, W)
    target_y: torch.Tensor  # (B, T, D)

    def to(self, device: torch.device | str) -> Batch:
        return Batch(*(t.to(device) for t in (self.context_x, self.context_y, self.target_x, self.target_y)))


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


@dataclass(frozen=True)
class TaskSpec:
    input_shape: tuple[int, ...]  # (C, H, W)
    label_dim: int
    label_kind: str = "vector"  # vector | angle (radians, periodic) | quaternion (w,x,y,z; q ~ -q) | binary
    label_period: float | None = None  # for angles, e.g. 2*pi


class Method:
    """Base class; subclasses set ``name``, ``version`` and ``defaults`` (hyperparameters)."""

    name: ClassVar[str]
    version: ClassVar[str]
    defaults: ClassVar[dict[str, Any]] = {}

    def __init__(self, spec: TaskSpec, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu") -> None:
        unknown = sorted(set(hparams or {}) - set(self.defaults))
        if unknown:
            raise ValueError(f"{self.name} has no hyperparameter {unknown[0]!r}")
        self.spec = spec
        self.hparams = {**self.defaults, **(hparams or {})}
        self.seed = seed
        self.device = torch.device(device)

    @classmethod
    def describe(cls, hparams: dict[str, Any]) -> tuple[list[str], set[str]]:
        """How tables name a configuration: short words for its defining choices (e.g. ``["max",
        "FCL"]``) and the hyperparameters those words account for. Default: no words."""
        return [], set()

    def train_step(self, batch: Batch) -> dict[str, float]:
        raise NotImplementedError

    def predict(self, batch: Batch) -> torch.Tensor:
        """Predicted target labels, shape (B, T, D)."""
        raise NotImplementedError

    # Optional hooks of the evaluation analyses. Every method has them; a method overrides one where
    # it can do better than the default.

    def predict_context_sizes(self, batch: Batch, sizes: list[int]) -> list[torch.Tensor]:
        """`predict` with the first K contexts, for each K in ``sizes`` (the error against context
        size). Default: K by K through `predict`; a method that encodes each image once overrides it."""
        return [self.predict(Batch(batch.context_x[:, :k], batch.context_y[:, :k], batch.target_x,
                                   batch.target_y)) for k in sizes]

    def task_representation(self, batch: Batch) -> torch.Tensor | None:
        """(B, R): one vector per task from its context (the clustering analysis), or None where the
        method has no task representation (the default; the analysis is then skipped)."""
        return None

    def predict_with_offset_error(self, batch: PoseBatch) -> tuple[torch.Tensor, torch.Tensor | None]:
        """6D pose: `predict` and the (B, T) keypoint-offset L1 error of each target image (the
        thesis' "L1 Loss"), or None where the method predicts no offsets (the default)."""
        return self.predict(batch), None

    def state_dict(self) -> dict[str, Any]:
        raise NotImplementedError

    def load_state_dict(self, state: dict[str, Any]) -> None:
        raise NotImplementedError
