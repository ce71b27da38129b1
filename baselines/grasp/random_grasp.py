"""``random``: random grasping, the thesis' dashed line. Every target grasp gets a quality drawn
uniformly from [0, 1] (so a closed loop executes a uniformly random candidate, and the error rate
is that of a coin flip); it learns nothing. The draws come from the method's own generator, seeded
by its seed, so a run gives the same scores again.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch

from baselines.api import GraspBatch, TaskSpec
from baselines.grasp.method import GraspMethod


class RandomGrasp(GraspMethod):
    name = "random"
    version = "0.1.0"
    defaults: ClassVar[dict[str, Any]] = {}

    def __init__(self, spec: TaskSpec, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu", precision: str = "fp32") -> None:
        super().__init__(spec, hparams, seed, device, precision)
        self.generator = torch.Generator().manual_seed(seed)

    def train_step(self, batch: GraspBatch) -> dict[str, float]:  # type: ignore[override]  # noqa: ARG002
        return {}

    def predict(self, batch: GraspBatch) -> torch.Tensor:  # type: ignore[override]
        return torch.rand(batch.target_z.shape, generator=self.generator).to(batch.target_z.device)

    def state_dict(self) -> dict[str, Any]:
        return {"generator": self.generator.get_state()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.generator.set_state(state["generator"])
