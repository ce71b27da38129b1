"""``context-mean``: predict, for every target, the mean label of the task's context set.

The lower bound every table shows: it uses the context labels but never looks at an image. Angles
use the circular mean, quaternions a sign-aligned normalised mean; binary outcomes (grasp success)
use the majority label.
"""

from __future__ import annotations

from typing import Any

import torch

from baselines.api import Batch, Method


def context_mean(context_y: torch.Tensor, kind: str, period: float | None = None) -> torch.Tensor:
    """(B, K, D) context labels -> (B, D) task prediction."""
    if kind == "angle":
        scale = 2 * torch.pi / (period or 2 * torch.pi)
        mean = torch.atan2(torch.sin(context_y * scale).mean(1), torch.cos(context_y * scale).mean(1))
        return torch.remainder(mean, 2 * torch.pi) / scale
    if kind == "quaternion":  # q and -q are one rotation: align signs to the first, average, normalise
        signs = torch.sign((context_y * context_y[:, :1]).sum(-1, keepdim=True))
        mean = (context_y * torch.where(signs == 0, 1.0, signs)).mean(1)
        return mean / mean.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    if kind == "binary":
        return (context_y.float().mean(1) >= 0.5).to(context_y.dtype)
    return context_y.mean(1)


class ContextMean(Method):
    name = "context-mean"
    version = "1.0.0"
    defaults: dict[str, Any] = {}

    def predict(self, batch: Batch) -> torch.Tensor:
        task = context_mean(batch.context_y, self.spec.label_kind, self.spec.label_period)
        return task[:, None, :].expand_as(batch.target_y)

    def train_step(self, batch: Batch) -> dict[str, float]:
        # Nothing to learn; report the training loss so curves exist for every method.
        return {"loss": float(((self.predict(batch) - batch.target_y) ** 2).mean())}

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state:
            raise ValueError("context-mean has no parameters")
