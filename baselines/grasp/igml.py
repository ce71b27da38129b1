"""``igml``: the thesis' IGML baseline (Guo et al. 2022): MAML (Finn et al. 2017) over the GQ-CNN.

Each object adapts the meta-parameters of `baselines.grasp.gqcnn.QualityNetwork` by ``inner_steps``
SGD steps of ``inner_lr`` on the binary cross-entropy over its context grasps (`baselines.maml.adapt`,
all objects of a batch at once through ``vmap``); the outer loss is the adapted network's on the
targets, minimised by Adam at ``lr``, second order unless ``first_order``. An empty context adapts
nothing: the prediction is the meta-parameters'. ``predict`` adapts the same way. ``adapt`` chooses
what the inner loop updates: ``all`` parameters (MAML) or the quality ``head`` only (the GQ-CNN
then runs once per batch).

Layers: those of `baselines.grasp.gqcnn` (``width`` 16, ``hidden`` 128).
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch
from torch.func import functional_call, vmap

from baselines.api import GraspBatch
from baselines.grasp.gqcnn import QualityNetwork, flat
from baselines.grasp.method import LearntGraspMethod, quality_loss
from baselines.hyperparameters import AT_LEAST_ONE, POSITIVE, Rule
from baselines.maml import Params, adapt


class IGML(LearntGraspMethod):
    name = "igml"
    version = "0.1.0"
    defaults: ClassVar[dict[str, Any]] = {"width": 16, "hidden": 128, "lr": 1e-3, "inner_lr": 0.1,
                                          "inner_steps": 1, "first_order": False, "adapt": "all"}
    rules: ClassVar[dict[str, Rule]] = {"width": AT_LEAST_ONE, "hidden": AT_LEAST_ONE, "lr": POSITIVE,
                                        "inner_lr": POSITIVE, "inner_steps": AT_LEAST_ONE,
                                        "adapt": Rule(choices=("all", "head"))}

    def build(self) -> QualityNetwork:
        h = self.hparams
        return QualityNetwork(h["width"], h["hidden"], self.spec.input_shape[-1])

    def _target_logits(self, batch: GraspBatch, create_graph: bool) -> torch.Tensor:
        """(B, T, 1) float32 logits of the targets after adapting to each object's context."""
        h = self.hparams
        k = batch.context_depth.shape[1]
        head_only = h["adapt"] == "head"
        module = self.net.head if head_only else self.net
        params: Params = dict(module.named_parameters())
        if not create_graph:
            params = {n: p.detach() for n, p in params.items()}

        if head_only:
            with self.autocast():
                depth = torch.cat([batch.context_depth, batch.target_depth], 1)
                z = torch.cat([batch.context_z, batch.target_z], 1)
                features = self.net.features(flat(depth), flat(z)).float().unflatten(0, depth.shape[:2])
            context_x, target_x = features[:, :k], features[:, k:]

            def forward(p: Params, x: torch.Tensor) -> torch.Tensor:
                return functional_call(self.net.head, p, (x,))
        else:
            context_x = (batch.context_depth, batch.context_z)
            target_x = (batch.target_depth, batch.target_z)

            def forward(p: Params, x: tuple[torch.Tensor, torch.Tensor]) -> torch.Tensor:
                with self.autocast():
                    return functional_call(self.net, p, x).float()

        if k == 0:
            return vmap(lambda tx: forward(params, tx))(target_x)

        def one(cx, cy, tx) -> torch.Tensor:
            adapted = adapt(forward, params, cx, cy, quality_loss, h["inner_steps"], h["inner_lr"],
                            h["first_order"] or not create_graph)
            return forward(adapted, tx)

        return vmap(one)(context_x, batch.context_y, target_x)

    def train_step(self, batch: GraspBatch) -> dict[str, float]:  # type: ignore[override]
        loss = quality_loss(self._target_logits(batch, create_graph=True), batch.target_y)
        return self._optimise(loss)

    def predict(self, batch: GraspBatch) -> torch.Tensor:  # type: ignore[override]
        with torch.enable_grad():  # the inner loop differentiates even when the caller does not
            return torch.sigmoid(self._target_logits(batch, create_graph=False)).detach()
