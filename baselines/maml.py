"""``maml``: Model-Agnostic Meta-Learning (Finn et al., 2017) for image regression, with ``torch.func``.

The network is the shared `ConvEncoder` and a small MLP head whose outputs, losses and decoding
follow the label kind (`baselines.losses.LabelHead`: MSE on a vector; a (cos, sin) pair per angle
with the cosine-sine loss; a quaternion with the sign-invariant loss, normalised on decoding).
Each task adapts the meta-parameters by ``inner_steps`` SGD steps of ``inner_lr`` on the loss over
its context set (``functional_call`` + ``grad``), all tasks of a batch at once (``vmap``); the outer
loss is the adapted model's loss on the target set, averaged over tasks, minimised by Adam with
``lr``. The meta-gradient is second-order (it differentiates through the inner updates) unless
``first_order``, which treats each inner gradient as a constant. ``predict`` adapts on the context
the same way (``eval_inner_steps``, default the training steps) and makes no outer update.

``adapt`` chooses what the inner loop updates: ``all`` parameters (plain MAML, as the thesis' and
its reference code's MAML) or only the ``head`` (the encoder then runs once per batch, not once per
inner step; much cheaper). Meta-regularisation (MR, Yin et al., 2020; thesis Eq. 3.7) needs
``head``: the parameters not adapted, here the encoder, become a factorised Gaussian
q(theta; mu, sigma) (`baselines.meta_regularization.GaussianWeights`), sampled once per training
batch by reparameterisation, and the outer loss gains ``mr_beta`` * KL(q || N(0, I)); ``predict``
uses the posterior mean. ``mr_beta = 0`` turns MR off.

``pixel_labels`` divides vector labels in pixels (Distractor centres) by the image side for
training, so losses and inner learning rates do not depend on the image size; predictions are
mapped back to pixels.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import torch
from torch import nn
from torch.func import functional_call, grad, vmap

from baselines.api import Batch, Method, TaskSpec, to_float32
from baselines.encoders import ConvEncoder
from baselines.hyperparameters import AT_LEAST_ONE, NON_NEGATIVE, POSITIVE, Rule
from baselines.losses import LabelHead
from baselines.meta_regularization import GaussianWeights

Params = dict[str, torch.Tensor]
Forward = Callable[[Params, torch.Tensor], torch.Tensor]  # (params, one task's inputs) -> raw outputs
Loss = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]  # (raw outputs, labels) -> mean loss


class Regressor(nn.Module):
    """(N, C, H, W) images -> (N, out_dim) raw outputs: `ConvEncoder` features, then a 2-layer MLP."""

    def __init__(self, in_channels: int, out_dim: int, feature_dim: int, hidden: int, width: int,
                 pool: int = 2) -> None:
        super().__init__()
        self.encoder = ConvEncoder(in_channels, feature_dim, width, pool=pool)
        self.head = nn.Sequential(nn.ReLU(), nn.Linear(feature_dim, hidden), nn.ReLU(),
                                  nn.Linear(hidden, out_dim))

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        return self.head(self.encoder(images))


def adapt(forward: Forward, params: Params, x: torch.Tensor, y: torch.Tensor, loss: Loss, steps: int,
          lr: float, first_order: bool = False) -> Params:
    """The inner loop of one task: ``steps`` SGD steps on ``loss`` over its context (x, y).

    The result stays a differentiable function of ``params`` (second order); with ``first_order``
    each inner gradient is detached, so d(adapted)/d(params) is the identity.
    """

    def context_loss(p: Params) -> torch.Tensor:
        return loss(forward(p, x), y)

    for _ in range(steps):
        g = grad(context_loss)(params)
        params = {k: p - lr * (g[k].detach() if first_order else g[k]) for k, p in params.items()}
    return params


def task_losses(forward: Forward, params: Params, context_x: torch.Tensor, context_y: torch.Tensor,
                target_x: torch.Tensor, target_y: torch.Tensor, loss: Loss, steps: int, lr: float,
                first_order: bool = False, vectorize: bool = True) -> torch.Tensor:
    """(B,) target losses after adapting to each task's context; tasks along the leading axis.

    ``vectorize`` maps over tasks with ``vmap``; otherwise a Python loop (same numbers, for tests
    and the perf suite).
    """

    def one(cx: torch.Tensor, cy: torch.Tensor, tx: torch.Tensor, ty: torch.Tensor) -> torch.Tensor:
        adapted = adapt(forward, params, cx, cy, loss, steps, lr, first_order)
        return loss(forward(adapted, tx), ty)

    if vectorize:
        return vmap(one)(context_x, context_y, target_x, target_y)
    return torch.stack([one(*task) for task in zip(context_x, context_y, target_x, target_y, strict=True)])


class MAML(Method):
    name = "maml"
    version = "1.0.0"
    defaults: ClassVar[dict[str, Any]] = {
        "inner_steps": 5,  # SGD steps on the context set per task, in training
        "inner_lr": 0.01,  # their step size
        "eval_inner_steps": None,  # steps in predict; None: inner_steps (the reference code used 20)
        "first_order": False,  # first-order MAML (inner gradients treated as constants)
        "adapt": "all",  # all | head: the parameters the inner loop updates
        "lr": 5e-4,  # outer Adam learning rate
        "mr_beta": 0.0,  # MR weight of KL(q(encoder) || N(0, I)); 0: off; needs adapt=head
        "pixel_labels": False,  # vector labels are pixel coordinates: train on y / image side
        "feature_dim": 128,  # ConvEncoder output
        "hidden": 128,  # MLP head width
        "width": 32,  # ConvEncoder base channels
        "pool": 2,  # ConvEncoder's pooled grid side
    }
    rules: ClassVar[dict[str, Rule]] = {
        "inner_steps": NON_NEGATIVE, "inner_lr": POSITIVE, "eval_inner_steps": Rule(0, kind=int),
        "adapt": Rule(choices=("all", "head")), "lr": POSITIVE, "mr_beta": NON_NEGATIVE,
        "feature_dim": AT_LEAST_ONE, "hidden": AT_LEAST_ONE, "width": AT_LEAST_ONE, "pool": AT_LEAST_ONE,
    }
    vectorize: bool = True  # vmap over tasks; False runs the per-task loop (tests, perf)

    @classmethod
    def describe(cls, hparams: dict[str, Any]) -> tuple[list[str], set[str]]:
        words = ["head" if hparams["adapt"] == "head" else "all weights"]
        if hparams["first_order"]:
            words.append("first order")
        return words, {"adapt", "first_order"}

    def __init__(self, spec: TaskSpec, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu", precision: str = "fp32") -> None:
        super().__init__(spec, hparams, seed, device, precision)
        h = self.hparams
        if h["adapt"] not in ("all", "head"):
            raise ValueError(f"maml: adapt must be 'all' or 'head', got {h['adapt']!r}")
        if h["mr_beta"] < 0 or (h["mr_beta"] > 0 and h["adapt"] != "head"):
            raise ValueError("maml: mr_beta must be >= 0, and MR (mr_beta > 0) needs adapt='head' "
                             "(it regularises the parameters the inner loop does not adapt)")
        if h["inner_steps"] < 0 or (h["eval_inner_steps"] is not None and h["eval_inner_steps"] < 0):
            raise ValueError("maml: inner steps must be >= 0")
        pixels = bool(h["pixel_labels"]) and spec.label_kind == "vector"
        self.labels = LabelHead(spec, scale=float(max(spec.input_shape[1:])) if pixels else 1.0)
        self.net = Regressor(spec.input_shape[0], self.labels.out_dim, h["feature_dim"], h["hidden"],
                             h["width"], h["pool"]).to(self.device)
        # Channels-last convolutions are 2-4x faster on a CPU (oneDNN's native layout), but they round
        # differently from the NCHW ones of the published fp32 records, and with per-task weights
        # under vmap (adapt=all) they are 3x slower: so bf16 with adapt=head only (benchmarks/PERF.md).
        self.memory_format = (torch.channels_last if precision == "bf16" and h["adapt"] == "head"
                              else torch.contiguous_format)
        self.net.encoder.to(memory_format=self.memory_format)
        # MR: the encoder's weights become a Gaussian posterior (its rho are the std parameters)
        self.mr = GaussianWeights(self.net.encoder).to(self.device) if h["mr_beta"] > 0 else None
        self.opt = torch.optim.Adam([*self.net.parameters(), *self.rho.parameters()], lr=h["lr"])
        self.steps = 0

    # -- the model, functionally ---------------------------------------------------------------------

    @property
    def rho(self) -> nn.ParameterDict:
        """The MR posterior's std parameters (empty without MR)."""
        return self.mr.rho if self.mr is not None else nn.ParameterDict()

    def _encoder_params(self, sample: bool) -> Params:
        if not sample or self.mr is None:
            return dict(self.net.encoder.named_parameters())
        return self.mr.sample()

    def kl(self) -> torch.Tensor:
        """KL(q(encoder weights) || N(0, I)) of the MR posterior (0 without MR)."""
        return self.mr.kl() if self.mr is not None else torch.zeros((), device=self.device)

    def _setup(self, context_x: torch.Tensor, target_x: torch.Tensor,
               sample: bool) -> tuple[Forward, Params, torch.Tensor, torch.Tensor]:
        """(forward, the parameters the inner loop adapts, context inputs, target inputs)."""
        if self.hparams["adapt"] == "all":
            bf16 = self.precision == "bf16"

            def forward(p: Params, x: torch.Tensor) -> torch.Tensor:
                if bf16:  # autocast does not reach a convolution with per-task (vmapped) weights
                    p, x = {k: v.bfloat16() for k, v in p.items()}, x.bfloat16()
                return functional_call(self.net, p, (x,))

            return forward, dict(self.net.named_parameters()), context_x, target_x
        # head only: encode every image of the batch once, with one posterior sample under MR
        b, k = context_x.shape[:2]
        images = torch.cat([context_x.flatten(0, 1), target_x.flatten(0, 1)]).contiguous(
            memory_format=self.memory_format)
        features = functional_call(self.net.encoder, self._encoder_params(sample), (images,))

        def forward_head(p: Params, f: torch.Tensor) -> torch.Tensor:
            return functional_call(self.net.head, p, (f,))

        return (forward_head, dict(self.net.head.named_parameters()),
                features[: b * k].unflatten(0, (b, k)), features[b * k:].unflatten(0, (b, -1)))

    def meta_loss(self, batch: Batch, sample: bool = True) -> tuple[torch.Tensor, torch.Tensor]:
        """(mean target loss over tasks, KL term) of a batch; differentiable in the meta-parameters."""
        h = self.hparams
        with self.autocast():  # inner loop included; the losses run in float32 (baselines.api.float32)
            forward, params, cx, tx = self._setup(batch.context_x, batch.target_x, sample)
            losses = task_losses(forward, params, cx, batch.context_y, tx, batch.target_y, self.labels.loss,
                                 h["inner_steps"], h["inner_lr"], h["first_order"], self.vectorize)
        return losses.mean(), self.kl()

    # -- the protocol --------------------------------------------------------------------------------

    def train_step(self, batch: Batch) -> dict[str, float]:
        target, kl = self.meta_loss(batch)
        loss = target + self.hparams["mr_beta"] * kl
        self.opt.zero_grad()
        loss.backward()
        self.opt.step()
        self.steps += 1
        out = {"loss": float(loss.detach()), "target_loss": float(target.detach())}
        if self.mr is not None:
            out["kl"] = float(kl.detach())
        return out

    def _adapted(self, batch: Batch, sizes: list[int], steps: int | None = None) -> list[torch.Tensor]:
        """Raw (B, T, out) target outputs after adapting to the first k contexts, for each k in
        ``sizes`` (no outer graph); with ``adapt=head`` every image is encoded once."""
        h = self.hparams
        steps = (h["inner_steps"] if h["eval_inner_steps"] is None else h["eval_inner_steps"]) \
            if steps is None else steps
        # the runner predicts under no_grad; the inner loop needs gradients
        with torch.enable_grad(), self.autocast():
            forward, params, cx, tx = self._setup(batch.context_x, batch.target_x, sample=False)
            params = {k: p.detach() for k, p in params.items()}
            cx, tx, cy = cx.detach(), tx.detach(), batch.context_y

            def one(cx: torch.Tensor, cy: torch.Tensor, tx: torch.Tensor) -> torch.Tensor:
                adapted = adapt(forward, params, cx, cy, self.labels.loss, steps, h["inner_lr"], True)
                return forward(adapted, tx)

            return [to_float32(vmap(one)(cx[:, :k], cy[:, :k], tx).detach()) for k in sizes]

    def adapted_outputs(self, batch: Batch, steps: int | None = None) -> torch.Tensor:
        """Raw (B, T, out) target outputs after adapting to each context (no outer graph)."""
        return self._adapted(batch, [batch.context_x.shape[1]], steps)[0]

    def predict_context_sizes(self, batch: Batch, sizes: list[int]) -> list[torch.Tensor]:
        """`predict` with the first k contexts of ``batch``, for each k in ``sizes``."""
        return [self.labels.labels(out) for out in self._adapted(batch, sizes)]

    def predict(self, batch: Batch) -> torch.Tensor:
        return self.labels.labels(self.adapted_outputs(batch))

    def state_dict(self) -> dict[str, Any]:
        return {"net": self.net.state_dict(), "rho": self.rho.state_dict(), "opt": self.opt.state_dict(),
                "steps": self.steps}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.net.load_state_dict(state["net"])
        self.rho.load_state_dict(state["rho"])
        self.opt.load_state_dict(state["opt"])
        self.steps = state["steps"]
