"""`GraspMethod`: what every grasping method shares: a binary task spec, the grasp-quality loss and
the context-size hook over `GraspBatch`; `LearntGraspMethod`: a network trained by Adam at ``lr``."""

from __future__ import annotations

from typing import Any

import torch
import torch.nn.functional as F
from torch import nn

from baselines.api import GraspBatch, Method, TaskSpec, float32


@float32
def quality_loss(logits: torch.Tensor, outcomes: torch.Tensor) -> torch.Tensor:
    """Binary cross-entropy of grasp-quality logits against outcomes (thesis Eq. 7.2), mean."""
    return F.binary_cross_entropy_with_logits(logits, outcomes)


class GraspMethod(Method):
    """Base of the grasping methods: ``predict`` gives Q in [0, 1], shape (B, T, 1)."""

    def __init__(self, spec: TaskSpec, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu", precision: str = "fp32") -> None:
        super().__init__(spec, hparams, seed, device, precision)
        if spec.label_kind != "binary" or spec.label_dim != 1:
            raise ValueError(f"{self.name} scores grasps: it takes one binary label, not "
                             f"{spec.label_dim}-d {spec.label_kind}")

    def predict_context_sizes(self, batch: GraspBatch, sizes: list[int]) -> list[torch.Tensor]:  # type: ignore[override]
        """`predict` with the first K context grasps, for each K in ``sizes``."""
        return [self.predict(batch.with_context(k)) for k in sizes]


class LearntGraspMethod(GraspMethod):
    """A grasping method with one network (`build`) trained by Adam at ``lr``; its state is the
    network's and the optimiser's."""

    def __init__(self, spec: TaskSpec, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu", precision: str = "fp32") -> None:
        super().__init__(spec, hparams, seed, device, precision)
        self.net = self.build().to(self.device)
        self.opt = torch.optim.Adam(self.net.parameters(), lr=self.hparams["lr"])

    def build(self) -> nn.Module:
        raise NotImplementedError

    def _optimise(self, loss: torch.Tensor) -> dict[str, float]:
        """One Adam step on ``loss``; the training step's report."""
        self.opt.zero_grad()
        loss.backward()
        self.opt.step()
        return {"loss": float(loss.detach())}

    def state_dict(self) -> dict[str, Any]:
        return {"net": self.net.state_dict(), "opt": self.opt.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.net.load_state_dict(state["net"])
        self.opt.load_state_dict(state["opt"])
