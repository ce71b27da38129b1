"""The example method of docs/extending.md: kernel regression over the context set.

A target's label is the softmax-weighted mean of the context labels, weighted by how alike a learnt
embedding finds the target and each context image (a matching network for regression). It averages
labels, so it takes vector labels only (a position, not an angle).
"""

from __future__ import annotations

from typing import Any

import torch
import torch.nn.functional as F

from baselines.api import Batch, Method, TaskSpec
from baselines.hyperparameters import AT_LEAST_ONE, POSITIVE, Rule


class KernelRegression(Method):
    name = "kernel-regression"
    version = "0.1.0"
    defaults: dict[str, Any] = {"dim": 32, "pool": 4, "temperature": 0.1, "lr": 1e-3}
    rules: dict[str, Rule] = {"dim": AT_LEAST_ONE, "pool": AT_LEAST_ONE, "temperature": POSITIVE,
                              "lr": POSITIVE}

    def __init__(self, spec: TaskSpec, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu", precision: str = "fp32") -> None:
        super().__init__(spec, hparams, seed, device, precision)  # checks hparams, merges them into defaults
        if spec.label_kind != "vector":
            raise ValueError(f"{self.name} averages labels: it takes vector labels, not {spec.label_kind}")
        pool = self.hparams["pool"]
        self.embed = torch.nn.Sequential(
            torch.nn.AdaptiveAvgPool2d(pool), torch.nn.Flatten(),
            torch.nn.Linear(spec.input_shape[0] * pool * pool, self.hparams["dim"]),
        ).to(self.device)
        self.opt = torch.optim.Adam(self.embed.parameters(), lr=self.hparams["lr"])

    def _embed(self, images: torch.Tensor) -> torch.Tensor:
        """(B, N, C, H, W) -> (B, N, dim), unit length."""
        return F.normalize(self.embed(images.flatten(0, 1)), dim=-1).unflatten(0, images.shape[:2])

    def _forward(self, batch: Batch) -> torch.Tensor:
        with self.autocast():  # bfloat16 under --precision bf16, nothing under fp32
            similarity = self._embed(batch.target_x) @ self._embed(batch.context_x).transpose(1, 2)
        weights = torch.softmax(similarity.float() / self.hparams["temperature"], dim=-1)  # (B, T, K)
        return weights @ batch.context_y  # (B, T, D), float32

    def train_step(self, batch: Batch) -> dict[str, float]:
        loss = F.mse_loss(self._forward(batch), batch.target_y)
        self.opt.zero_grad()
        loss.backward()
        self.opt.step()
        return {"loss": float(loss.detach())}

    @torch.no_grad()
    def predict(self, batch: Batch) -> torch.Tensor:
        return self._forward(batch)

    def state_dict(self) -> dict[str, Any]:
        return {"embed": self.embed.state_dict(), "opt": self.opt.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.embed.load_state_dict(state["embed"])
        self.opt.load_state_dict(state["opt"])
