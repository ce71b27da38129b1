"""A test-only trainable method: a linear map from pooled pixels and the context-label mean.

Small enough to train in milliseconds, with dropout so that the torch RNG matters for resuming.
It can send itself SIGTERM at a chosen step, to test checkpointing on a signal.
"""

from __future__ import annotations

import os
import signal

import torch

from baselines.api import Batch, Method


class LinearMethod(Method):
    name = "linear-test"
    version = "0.1.0"
    defaults = {"lr": 1e-2, "sigterm_at": -1}

    def __init__(self, spec, hparams=None, seed=0, device="cpu", precision="fp32"):
        super().__init__(spec, hparams, seed, device, precision)
        c = spec.input_shape[0]
        self.net = torch.nn.Sequential(
            torch.nn.Dropout(0.2), torch.nn.Linear(c * 16 + spec.label_dim, spec.label_dim)
        )
        self.opt = torch.optim.Adam(self.net.parameters(), lr=self.hparams["lr"])
        self.steps = 0

    def _forward(self, batch: Batch) -> torch.Tensor:
        b, t = batch.target_x.shape[:2]
        pooled = torch.nn.functional.adaptive_avg_pool2d(batch.target_x.flatten(0, 1), 4).flatten(1)
        context = batch.context_y
        if not context.shape[1]:  # no context set (a supervised kind): no prior
            context = context.new_zeros(b, 1, self.spec.label_dim)
        prior = context.mean(1, keepdim=True).expand(b, t, -1).flatten(0, 1)
        with self.autocast():
            out = self.net(torch.cat([pooled, prior], 1))
        return out.float().view(b, t, -1) + prior.view(b, t, -1)

    def train_step(self, batch: Batch) -> dict[str, float]:
        self.net.train()
        loss = ((self._forward(batch) - batch.target_y) ** 2).mean()
        self.opt.zero_grad()
        loss.backward()
        self.opt.step()
        self.steps += 1
        if self.steps == self.hparams["sigterm_at"]:
            os.kill(os.getpid(), signal.SIGTERM)
        return {"loss": float(loss.detach())}

    def predict(self, batch: Batch) -> torch.Tensor:
        self.net.eval()
        return self._forward(batch)

    def state_dict(self):
        return {"net": self.net.state_dict(), "opt": self.opt.state_dict(), "steps": self.steps}

    def load_state_dict(self, state):
        self.net.load_state_dict(state["net"])
        self.opt.load_state_dict(state["opt"])
        self.steps = state["steps"]
