"""``condex``: ConDex (thesis Sec. 7.3.3), a Conditional Neural Process over GQ-CNN features.

The encoder h maps each context grasp (depth crop, grasp depth z, outcome y) to r_i: the GQ-CNN
features of (crop, z) joined to y, then an MLP; the mean over the context (CNP's aggregator) is the
object's representation r (zeros for an empty context). The decoder g maps the target grasp's
GQ-CNN features joined to r to a quality logit; binary cross-entropy on the targets (Eq. 7.2). The
GQ-CNN is shared by the encoder and the decoder. Only r changes with the context, so the context
can grow one executed grasp at a time (the closed loop's accumulated context).

Layers (not in the thesis; sized for a CPU): the GQ-CNN of `baselines.grasp.gqcnn` (``width`` 16,
``hidden`` 128); h: fc ``dim`` -> ReLU -> fc ``dim``; g: fc ``dim`` -> ReLU -> fc ``dim`` -> ReLU
-> fc 1, ``dim`` 128.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch
from torch import nn

from baselines.api import GraspBatch
from baselines.cnp import mlp
from baselines.grasp.gqcnn import GQCNN, flat
from baselines.grasp.method import LearntGraspMethod, quality_loss
from baselines.hyperparameters import AT_LEAST_ONE, POSITIVE, Rule


class ConDexNetwork(nn.Module):
    def __init__(self, width: int, hidden: int, dim: int, crop: int) -> None:
        super().__init__()
        self.features = GQCNN(width, hidden, crop)
        self.encoder = mlp([hidden + 1, dim, dim])
        self.decoder = mlp([hidden + dim, dim, dim, 1])
        self.dim = dim

    def features_of(self, depth: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        """(B, N, 1, H, W), (B, N, 1) -> (B, N, hidden); (B, 0, hidden) for no grasps."""
        if depth.shape[1] == 0:
            return depth.new_zeros(*depth.shape[:2], self.features.joint[0].out_features)
        return self.features(flat(depth), flat(z)).unflatten(0, depth.shape[:2])

    def representations(self, features: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """r_i of each context grasp, (B, K, dim)."""
        return self.encoder(torch.cat([features, y.to(features.dtype)], -1))

    def decode(self, r: torch.Tensor, target_features: torch.Tensor) -> torch.Tensor:
        """(B, dim) object representations, (B, T, hidden) -> (B, T, 1) logits."""
        r = r[:, None].expand(-1, target_features.shape[1], -1)
        return self.decoder(torch.cat([target_features, r], -1))


class ConDex(LearntGraspMethod):
    name = "condex"
    version = "0.1.0"
    defaults: ClassVar[dict[str, Any]] = {"width": 16, "hidden": 128, "dim": 128, "lr": 1e-3}
    rules: ClassVar[dict[str, Rule]] = {"width": AT_LEAST_ONE, "hidden": AT_LEAST_ONE, "dim": AT_LEAST_ONE,
                                        "lr": POSITIVE}

    def build(self) -> ConDexNetwork:
        h = self.hparams
        return ConDexNetwork(h["width"], h["hidden"], h["dim"], self.spec.input_shape[-1])

    def _logits_for_sizes(self, batch: GraspBatch, sizes: list[int]) -> list[torch.Tensor]:
        """(B, T, 1) float32 logits with the first K contexts, for each K in ``sizes``; every grasp
        is encoded once and the mean over the first K representations is a running sum."""
        k = batch.context_depth.shape[1]
        with self.autocast():
            depth = torch.cat([batch.context_depth, batch.target_depth], 1)
            z = torch.cat([batch.context_z, batch.target_z], 1)
            features = self.net.features_of(depth, z)
            r_i = self.net.representations(features[:, :k], batch.context_y)
            running = torch.cat([r_i.new_zeros(r_i.shape[0], 1, r_i.shape[2]), r_i.float().cumsum(1)], 1)
            out = []
            for size in sizes:
                r = running[:, size] / max(size, 1)  # zeros for an empty context
                out.append(self.net.decode(r.to(features.dtype), features[:, k:]).float())
        return out

    def train_step(self, batch: GraspBatch) -> dict[str, float]:  # type: ignore[override]
        (logits,) = self._logits_for_sizes(batch, [batch.context_depth.shape[1]])
        loss = quality_loss(logits, batch.target_y)
        return self._optimise(loss)

    @torch.no_grad()
    def predict(self, batch: GraspBatch) -> torch.Tensor:  # type: ignore[override]
        return torch.sigmoid(self._logits_for_sizes(batch, [batch.context_depth.shape[1]])[0])

    @torch.no_grad()
    def predict_context_sizes(self, batch: GraspBatch, sizes: list[int]) -> list[torch.Tensor]:  # type: ignore[override]
        return [torch.sigmoid(x) for x in self._logits_for_sizes(batch, sizes)]

    @torch.no_grad()
    def task_representation(self, batch: GraspBatch) -> torch.Tensor:  # type: ignore[override]
        """r, the mean of the context representations (B, dim)."""
        k = batch.context_depth.shape[1]
        features = self.net.features_of(batch.context_depth, batch.context_z)
        r_i = self.net.representations(features, batch.context_y)
        return r_i.mean(1) if k else r_i.new_zeros(r_i.shape[0], self.net.dim)
