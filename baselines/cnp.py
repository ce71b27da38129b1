"""``cnp``: the Conditional Neural Process of the thesis' chapter 3, with its aggregators and FCL.

A shared convolutional encoder maps every image to a feature. Each context feature is joined to
its embedded label and mapped by an MLP to a representation r_i = h(x_i, y_i); an aggregator
(`baselines.aggregators`: mean, max, Bayesian aggregation or cross-attention) turns the context
representations into a task representation; an MLP decoder maps (target feature, task
representation) to the label. The loss depends on the label kind (`baselines.losses.LabelHead`).

FCL (functional contrastive learning, Sec. 3.3.4): when ``fcl_weight`` > 0 the target set is
encoded with its labels too; the max over each set's r_i gives a positive pair per task, the other
tasks of the batch are the negatives, and NT-Xent at temperature ``temperature`` is added to the
task loss with that weight. The decoder never sees target labels.

MR (meta-regularisation, Yin et al. 2020; thesis Eq. 3.7): when ``mr_beta`` > 0 the image encoder's
weights become a factorised Gaussian (`baselines.meta_regularization.GaussianWeights`), sampled
once per training batch (one draw for the context and the target images), and ``mr_beta`` *
KL(q || N(0, I)) is added to the loss; predictions use the means. The image encoder is the part
that maps a target image to the decoder's input, so it is where a CNP can memorise the training
tasks (the thesis' code and Yin et al.'s MR-CNP make it stochastic too); the encoder of (x, y)
pairs, the aggregator and the decoder stay deterministic.

`CNP.task_representation` gives one vector per task from its context alone, for the clustering
analysis (thesis Table 3.11): the aggregated representation for ``mean`` and ``max``, the
posterior mean for ``ba``, and for ``ca`` (whose representation depends on the target) the max over
the contexts' r_i, FCL's task representation.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch
from torch import nn
from torch.func import functional_call

from baselines.aggregators import AGGREGATORS, BayesianAggregation, Pooling, make_aggregator
from baselines.api import Batch, Method, TaskSpec, to_float32
from baselines.encoders import ConvEncoder
from baselines.hyperparameters import AT_LEAST_ONE, NON_NEGATIVE, POSITIVE, Rule
from baselines.losses import LabelHead, nt_xent
from baselines.meta_regularization import GaussianWeights


def mlp(sizes: list[int]) -> nn.Sequential:
    """Linear layers with ReLU between them (none after the last)."""
    layers: list[nn.Module] = []
    for i, (n_in, n_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        layers.append(nn.Linear(n_in, n_out))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class CNPNetwork(nn.Module):
    """Images (B, N, C, H, W) and encoded labels -> raw outputs per target (B, T, out_dim)."""

    def __init__(self, channels: int, label_in: int, label_out: int, aggregator: str, dim: int = 256,
                 width: int = 32, label_embedding: int = 32, heads: int = 4, pool: int = 2) -> None:
        super().__init__()
        # channels-last convolutions are about 1.6x faster on a CPU (oneDNN's native layout)
        self.images = ConvEncoder(channels, dim, width=width, pool=pool).to(memory_format=torch.channels_last)
        self.embed = nn.Sequential(nn.Linear(label_in, label_embedding), nn.ReLU())
        self.encoder = mlp([dim + label_embedding, dim, dim, dim])
        self.aggregator = make_aggregator(aggregator, dim, key_dim=dim, heads=heads)
        self.decoder = mlp([dim + self.aggregator.out_dim, dim, dim, label_out])

    def represent(self, features: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
        """r = h(x, y): (B, N, dim) image features and (B, N, label_in) labels -> (B, N, dim)."""
        return self.encoder(torch.cat([features, self.embed(labels)], -1))

    def features(self, images: torch.Tensor, weights: dict[str, torch.Tensor] | None = None) -> torch.Tensor:
        """(B, N, C, H, W) images -> (B, N, dim), with the image encoder's own or the given weights."""
        flat = images.flatten(0, 1).contiguous(memory_format=torch.channels_last)
        out = self.images(flat) if weights is None else functional_call(self.images, weights, (flat,))
        return out.unflatten(0, images.shape[:2])

    def forward(self, context_x: torch.Tensor, context_labels: torch.Tensor, target_x: torch.Tensor,
                target_labels: torch.Tensor | None = None, weights: dict[str, torch.Tensor] | None = None
                ) -> tuple[torch.Tensor, tuple[torch.Tensor, torch.Tensor] | None]:
        """Raw outputs and, given target labels, FCL's pair (max_i r_C,i, max_j r_T,j), each (B, dim).
        ``weights`` replace the image encoder's parameters (MR's sampled weights)."""
        k = context_x.shape[1]
        features = self.features(torch.cat([context_x, target_x], 1), weights)  # one conv pass, both sets
        context, target = features[:, :k], features[:, k:]
        r = self.represent(context, context_labels)
        out = self.decode(r, context, target)
        if target_labels is None:
            return out, None
        return out, (r.amax(1), self.represent(target, target_labels).amax(1))

    def decode(self, r: torch.Tensor, context: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """Raw outputs (B, T, out) from context representations and context and target features."""
        return self.decoder(torch.cat([target, self.aggregator(r, context, target)], -1))

    def outputs_for_sizes(self, context_x: torch.Tensor, context_labels: torch.Tensor, target_x: torch.Tensor,
                          sizes: list[int]) -> list[torch.Tensor]:
        """`forward`'s outputs with the first n contexts, for each n in ``sizes``; images encoded once."""
        k = context_x.shape[1]
        features = self.features(torch.cat([context_x, target_x], 1))
        context, target = features[:, :k], features[:, k:]
        r = self.represent(context, context_labels)
        return [self.decode(r[:, :n], context[:, :n], target) for n in sizes]

    def task_representation(self, context_x: torch.Tensor, context_labels: torch.Tensor) -> torch.Tensor:
        """(B, R): one representation per task from its context (see the module docstring)."""
        features = self.features(context_x)
        r = self.represent(features, context_labels)
        agg = self.aggregator
        if isinstance(agg, BayesianAggregation):
            return agg.posterior(r)[0]
        if isinstance(agg, Pooling):
            return agg(r, features, features[:, :1])[:, 0]
        return r.amax(1)


class CNP(Method):
    name = "cnp"
    version = "1.0.0"
    defaults: dict[str, Any] = {
        "aggregator": "max",  # mean | max | ba | ca
        "lr": 1e-4,  # Adam
        "dim": 256,  # image feature, representation and hidden width
        "width": 32,  # channels of the first conv block
        "pool": 2,  # the encoder's last map is average-pooled to pool x pool (baselines.encoders)
        "label_embedding": 32,
        "heads": 4,  # cross-attention heads (ca only)
        "fcl_weight": 0.0,  # > 0 turns FCL on
        "temperature": 0.07,  # NT-Xent's tau
        "label_scale": 1.0,  # vector labels are divided by this for training; "image": the image side
        "mr_beta": 0.0,  # MR weight of KL(q(image encoder) || N(0, I)); 0: off
    }
    rules: ClassVar[dict[str, Rule]] = {
        "aggregator": Rule(choices=AGGREGATORS), "lr": POSITIVE, "dim": AT_LEAST_ONE,
        "width": AT_LEAST_ONE, "pool": AT_LEAST_ONE, "label_embedding": AT_LEAST_ONE,
        "heads": AT_LEAST_ONE, "fcl_weight": NON_NEGATIVE, "temperature": POSITIVE,
        "label_scale": Rule(0, above=True, choices=("image",)), "mr_beta": NON_NEGATIVE,
    }
    AGGREGATOR_NAMES = {"mean": "mean", "max": "max", "ba": "BA", "ca": "CA"}

    @classmethod
    def describe(cls, hparams: dict[str, Any]) -> tuple[list[str], set[str]]:
        words = [cls.AGGREGATOR_NAMES.get(hparams["aggregator"], str(hparams["aggregator"]))]
        weight = hparams["fcl_weight"]
        if weight > 0:
            words.append("FCL" if weight == 1 else f"FCL {weight:g}")
        return words, {"aggregator", "fcl_weight"}

    def __init__(self, spec: TaskSpec, hparams: dict[str, Any] | None = None, seed: int = 0,
                 device: str = "cpu", precision: str = "fp32") -> None:
        super().__init__(spec, hparams, seed, device, precision)
        hp = self.hparams  # checked against `rules` by Method
        scale = spec.input_shape[-1] if hp["label_scale"] == "image" else hp["label_scale"]
        self.head = LabelHead(spec, float(scale))
        # The initial weights are a function of the seed alone; the global RNG is left as found.
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(seed)
            self.net = CNPNetwork(spec.input_shape[0], self.head.in_dim, self.head.out_dim, hp["aggregator"],
                                  hp["dim"], hp["width"], hp["label_embedding"], hp["heads"],
                                  hp["pool"]).to(self.device)
        self.mr = GaussianWeights(self.net.images).to(self.device) if hp["mr_beta"] > 0 else None
        mr_params = list(self.mr.parameters()) if self.mr is not None else []
        self.opt = torch.optim.Adam([*self.net.parameters(), *mr_params], lr=hp["lr"])
        self.steps = 0

    @property
    def fcl(self) -> bool:
        return self.hparams["fcl_weight"] > 0

    def train_step(self, batch: Batch) -> dict[str, float]:
        self.net.train()
        weights = self.mr.sample() if self.mr is not None else None
        with self.autocast():  # the losses run in float32 (baselines.api.float32)
            out, pair = self.net(batch.context_x, self.head.inputs(batch.context_y), batch.target_x,
                                 self.head.inputs(batch.target_y) if self.fcl else None, weights)
            task_loss = self.head.loss(out, batch.target_y)
            losses = {"task_loss": task_loss}
            loss = task_loss
            if pair is not None:
                losses["fcl_loss"] = nt_xent(*pair, self.hparams["temperature"])
                loss = loss + self.hparams["fcl_weight"] * losses["fcl_loss"]
        if self.mr is not None:
            losses["kl"] = self.mr.kl()
            loss = loss + self.hparams["mr_beta"] * losses["kl"]
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        self.opt.step()
        self.steps += 1
        return {"loss": float(loss.detach()), **{k: float(v.detach()) for k, v in losses.items()}}

    @torch.no_grad()
    def predict(self, batch: Batch) -> torch.Tensor:
        self.net.eval()
        with self.autocast():
            out, _ = self.net(batch.context_x, self.head.inputs(batch.context_y), batch.target_x)
        return self.head.labels(out)

    @torch.no_grad()
    def predict_context_sizes(self, batch: Batch, sizes: list[int]) -> list[torch.Tensor]:
        """`predict` with the first k contexts of ``batch``, for each k in ``sizes`` (each image
        encoded once: the error-against-context-size curve)."""
        self.net.eval()
        with self.autocast():
            outs = self.net.outputs_for_sizes(batch.context_x, self.head.inputs(batch.context_y),
                                              batch.target_x, sizes)
        return [self.head.labels(out) for out in outs]

    @torch.no_grad()
    def task_representation(self, batch: Batch) -> torch.Tensor:
        """(B, R) task representations from the contexts of ``batch`` (targets unused)."""
        self.net.eval()
        with self.autocast():
            representation = self.net.task_representation(batch.context_x, self.head.inputs(batch.context_y))
        return to_float32(representation)

    def state_dict(self) -> dict[str, Any]:
        state = {"net": self.net.state_dict(), "opt": self.opt.state_dict(), "steps": self.steps}
        if self.mr is not None:
            state["mr"] = self.mr.state_dict()
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.net.load_state_dict(state["net"])
        if self.mr is not None:
            self.mr.load_state_dict(state["mr"])
        self.opt.load_state_dict(state["opt"])
        self.steps = int(state["steps"])
