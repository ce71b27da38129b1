"""``dexnet``: DexNet 2.0's GQ-CNN (`baselines.grasp.gqcnn`) trained on the grasps of our training
objects, ignoring the context: every grasp of a batch (context and target) is a labelled training
sample, and a prediction depends on the target grasp alone. Trained on the ``--homogeneous``
variant of a dataset it is the thesis' pretrained DexNet, which never saw heterogeneous physics.

Adam at ``lr``; binary cross-entropy.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch

from baselines.api import GraspBatch
from baselines.grasp.gqcnn import QualityNetwork, flat
from baselines.grasp.method import LearntGraspMethod, quality_loss
from baselines.hyperparameters import AT_LEAST_ONE, POSITIVE, Rule


class DexNet(LearntGraspMethod):
    name = "dexnet"
    version = "0.1.0"
    defaults: ClassVar[dict[str, Any]] = {"width": 16, "hidden": 128, "lr": 1e-3}
    rules: ClassVar[dict[str, Rule]] = {"width": AT_LEAST_ONE, "hidden": AT_LEAST_ONE, "lr": POSITIVE}

    def build(self) -> QualityNetwork:
        h = self.hparams
        return QualityNetwork(h["width"], h["hidden"], self.spec.input_shape[-1])

    def _logits(self, depth: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        """(B, N, 1, H, W), (B, N, 1) -> (B, N, 1) float32 logits."""
        with self.autocast():
            out = self.net(flat(depth), flat(z))
        return out.float().unflatten(0, depth.shape[:2])

    def train_step(self, batch: GraspBatch) -> dict[str, float]:  # type: ignore[override]
        depth = torch.cat([batch.context_depth, batch.target_depth], 1)
        z = torch.cat([batch.context_z, batch.target_z], 1)
        y = torch.cat([batch.context_y, batch.target_y], 1)
        loss = quality_loss(self._logits(depth, z), y)
        return self._optimise(loss)

    @torch.no_grad()
    def predict(self, batch: GraspBatch) -> torch.Tensor:  # type: ignore[override]
        return torch.sigmoid(self._logits(batch.target_depth, batch.target_z))

    def predict_context_sizes(self, batch: GraspBatch, sizes: list[int]) -> list[torch.Tensor]:  # type: ignore[override]
        q = self.predict(batch)  # the context changes nothing
        return [q for _ in sizes]
