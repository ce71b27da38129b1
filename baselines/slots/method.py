"""`SlotMethod`: what Slot Attention and IODINE share as `baselines.api.Method`s of the discovery
kind: hyperparameters (the init and its clustering, slots, widths), Adam with a linear warm-up and
an exponential decay (Goyal et al., 2017; the thesis' Sec. 6.4.4), training on a batch of images and
prediction of a `DiscoveryPrediction` with the test-time slot count and iterations the batch asks for.

A host implements ``forward(images, slots, iterations) -> Output`` (its loss and its composite).
Prediction runs on its own fixed random stream (`EVAL_STREAM`), so that evaluating never moves the
training stream (resumed runs see the same draws) and every evaluation of a checkpoint is the same.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import torch
from torch import Tensor, nn

from baselines.api import DiscoveryBatch, DiscoveryPrediction, Method, TaskSpec
from baselines.hyperparameters import AT_LEAST_ONE, POSITIVE, Rule
from baselines.slots import inits
from baselines.slots.networks import DECODERS, check_size

EVAL_STREAM = 2**31 - 1

COMMON_DEFAULTS: dict[str, Any] = {
    "init": "random",
    "slots": 5,  # K (the discovery kind sets the dataset's: 5 dsprites and chairs, 7 clevr6)
    "width": 32,  # CNN channels (paper 64)
    "hidden": 64,  # MLP hidden units
    "decoder": "upsample",  # the spatial broadcast decoder's grid (networks.DECODERS)
    "warmup": 200,  # steps of linear learning-rate warm-up (paper 10,000 of 500,000)
    "half_life": 5000,  # steps over which the learning rate halves (paper 100,000)
    "seeds": 20,  # mean-shift starts
    # mean-shift's Gaussian bandwidth and merge radius, in feature units, by the thesis' rule: at
    # initialisation the slot count varies and sits at neither 1 nor 20 (scripts/
    # slots_meanshift_bandwidth.py --images 64 on dsprites small, Glorot weights, feature std 0.80:
    # 8-18 slots, mean 12.6, none at 1 or 20)
    "sigma": 0.15,
    "epsilon": 1.0,
}
COMMON_RULES: dict[str, Rule] = {
    "slots": AT_LEAST_ONE,
    "width": AT_LEAST_ONE,
    "hidden": AT_LEAST_ONE,
    "decoder": Rule(choices=DECODERS),
    "warmup": Rule(0),
    "half_life": POSITIVE,
    "seeds": AT_LEAST_ONE,
    "sigma": POSITIVE,
    "epsilon": POSITIVE,
}


@dataclass
class Output:
    loss: Tensor  # scalar, what train_step minimises
    reconstruction: Tensor  # (B, 3, H, W)
    masks: Tensor  # (B, S, H, W)
    valid: Tensor  # (B, S) bool


class SlotMethod(Method):
    """Base of the slot hosts; subclasses set ``name``, ``defaults``, ``rules``, build ``self.net``
    (an `nn.Module` holding every parameter) in ``build`` and give ``forward``."""

    host_samples: ClassVar[bool] = True  # the random init draws slots (IODINE: its lambda_0)

    def __init__(
        self,
        spec: TaskSpec,
        hparams: dict[str, Any] | None = None,
        seed: int = 0,
        device: str = "cpu",
        precision: str = "fp32",
    ) -> None:
        super().__init__(spec, hparams, seed, device, precision)
        if spec.input_shape[0] != 3:
            raise ValueError(f"{self.name} takes RGB images, got {spec.input_shape[0]} channels")
        check_size(spec.input_shape, self.hparams["decoder"])
        self.net = self.build().to(self.device)
        self.opt = torch.optim.Adam(self.net.parameters(), lr=self.hparams["lr"])
        warmup, half_life = self.hparams["warmup"], self.hparams["half_life"]
        self.schedule = torch.optim.lr_scheduler.LambdaLR(
            self.opt, lambda step: min(1.0, (step + 1) / max(1, warmup)) * 0.5 ** (step / half_life)
        )

    def build(self) -> nn.Module:
        raise NotImplementedError

    def make_init(self, dim: int, out: int) -> inits.SlotInit:
        hp = self.hparams
        return inits.build(
            hp["init"],
            hp["slots"],
            dim,
            out,
            hp["hidden"],
            self.host_samples,
            hp["seeds"],
            hp["sigma"],
            hp["epsilon"],
        )

    def forward(self, images: Tensor, slots: int | None, iterations: int | None) -> Output:
        raise NotImplementedError

    @classmethod
    def describe(cls, hparams: dict[str, Any]) -> tuple[list[str], set[str]]:
        return [hparams.get("init", cls.defaults["init"])], {"init"}

    def train_step(self, batch: DiscoveryBatch) -> dict[str, float]:
        self.net.train()
        out = self.forward(batch.images, None, None)
        self.opt.zero_grad()
        out.loss.backward()
        self.opt.step()
        self.schedule.step()
        return {"loss": float(out.loss.detach()), "slots": float(out.valid.sum(1).float().mean())}

    def predict(self, batch: DiscoveryBatch) -> DiscoveryPrediction:
        self.net.eval()
        devices = [self.device] if self.device.type == "cuda" else []
        with torch.random.fork_rng(devices=devices):
            torch.manual_seed(EVAL_STREAM)
            out = self.forward(batch.images, batch.slots, batch.iterations)
        masks = out.masks.detach().float() * out.valid[..., None, None]
        return DiscoveryPrediction(out.reconstruction.detach().float(), masks, out.valid.sum(1))

    def state_dict(self) -> dict[str, Any]:
        return {
            "net": self.net.state_dict(),
            "opt": self.opt.state_dict(),
            "schedule": self.schedule.state_dict(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.net.load_state_dict(state["net"])
        self.opt.load_state_dict(state["opt"])
        self.schedule.load_state_dict(state["schedule"])
