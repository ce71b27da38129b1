"""The protocol every baseline implements: tensors in, tensors out.

A method is built from a `TaskSpec` (input shape and label layout), its hyperparameters and a
seed; the runner calls ``train_step`` on training batches, ``predict`` on evaluation batches and
``state_dict`` / ``load_state_dict`` to checkpoint. Nothing here knows about files or datasets.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import torch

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

    # Optional, for the evaluation analyses (benchmarks.analyses); methods without them are skipped
    # or, for the first, evaluated K by K through `predict`:
    #   predict_context_sizes(batch, sizes) -> list of `predict` with the first k contexts, k in sizes
    #   task_representation(batch) -> (B, R) one vector per task from its context

    def state_dict(self) -> dict[str, Any]:
        raise NotImplementedError

    def load_state_dict(self, state: dict[str, Any]) -> None:
        raise NotImplementedError
