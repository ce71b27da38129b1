"""Permutation-invariant aggregators of a CNP: context representations -> a task representation.

Every aggregator maps context representations ``r`` (B, K, R), the context image features
``keys`` (B, K, F) and the target image features ``queries`` (B, T, F) to one representation per
target, (B, T, out_dim). ``mean`` and ``max`` (Garnelo et al. 2018; the thesis' default) and
``ba`` (Bayesian aggregation, Volpp et al. 2021) give every target of a task the same one; ``ca``
(cross-attention, the deterministic path of an ANP without self-attention, Kim et al. 2019) gives
each target its own. None depends on the order of the contexts.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn

from baselines.api import float32

AGGREGATORS = ("mean", "max", "ba", "ca")


class Pooling(nn.Module):
    """``mean`` or ``max`` over the contexts, broadcast to every target."""

    def __init__(self, dim: int, mode: str) -> None:
        super().__init__()
        self.mode = mode
        self.out_dim = dim

    def forward(self, r: torch.Tensor, keys: torch.Tensor, queries: torch.Tensor) -> torch.Tensor:
        task = r.mean(1) if self.mode == "mean" else r.amax(1)
        return task[:, None, :].expand(-1, queries.shape[1], -1)


@float32
def gaussian_posterior(mu: torch.Tensor, var: torch.Tensor, prior_mu: torch.Tensor,
                       prior_var: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Posterior of z ~ N(prior_mu, prior_var) after observations r_i ~ N(z, var_i), per dimension.

    Volpp et al. 2021, Eq. 8: var_z = 1 / (1 / var_0 + sum_i 1 / var_i) and
    mu_z = mu_0 + var_z * sum_i (r_i - mu_0) / var_i, for mu, var of shape (B, K, R) and a prior
    broadcastable to (B, R). Returns (mu_z, var_z), each (B, R).
    """
    precision = 1.0 / var
    post_var = 1.0 / (1.0 / prior_var + precision.sum(1))
    post_mu = prior_mu + post_var * (precision * (mu - prior_mu.unsqueeze(-2))).sum(1)
    return post_mu, post_var


class BayesianAggregation(nn.Module):
    """Each context emits a mean and a variance; the task is the Gaussian posterior of a learnt prior.

    The decoder gets the posterior mean and variance, concatenated (out_dim = 2 R).
    """

    def __init__(self, dim: int) -> None:
        super().__init__()
        self.mean = nn.Linear(dim, dim)
        self.raw_var = nn.Linear(dim, dim)
        self.prior_mu = nn.Parameter(torch.zeros(dim))
        self.prior_log_var = nn.Parameter(torch.zeros(dim))  # N(0, I) at initialisation
        self.out_dim = 2 * dim

    def posterior(self, r: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        var = 1e-4 + F.softplus(self.raw_var(r))  # bounded below: one context cannot claim certainty
        return gaussian_posterior(self.mean(r), var, self.prior_mu, self.prior_log_var.exp())

    def forward(self, r: torch.Tensor, keys: torch.Tensor, queries: torch.Tensor) -> torch.Tensor:
        mu, var = self.posterior(r)
        return torch.cat([mu, var], -1)[:, None, :].expand(-1, queries.shape[1], -1)


class CrossAttention(nn.Module):
    """Multi-head cross-attention from each target image to the context images; values are ``r``.

    Keys and queries share one projection of the image features (as in the ANP, where both come
    from one MLP of x), and each head scores them by cosine similarity times a learnt scale (at
    most 100, starting at 10, as Swin v2 does): a target identical to a context then scores that
    context highest in every head, whatever the weights, which a raw dot product does not promise.
    """

    def __init__(self, key_dim: int, dim: int, heads: int) -> None:
        super().__init__()
        if dim % heads:
            raise ValueError(f"the representation size {dim} is not divisible by {heads} heads")
        self.heads = heads
        self.project = nn.Linear(key_dim, dim)
        self.values = nn.Linear(dim, dim)
        self.out = nn.Linear(dim, dim)
        self.log_scale = nn.Parameter(torch.full((heads, 1, 1), math.log(10.0)))
        self.out_dim = dim

    def _split(self, x: torch.Tensor) -> torch.Tensor:
        return x.unflatten(-1, (self.heads, -1)).transpose(1, 2)  # (B, H, N, dim / H)

    @float32
    def weights(self, keys: torch.Tensor, queries: torch.Tensor) -> torch.Tensor:
        """Attention weights (B, H, T, K), rows summing to one."""
        k = F.normalize(self._split(self.project(keys)), dim=-1)
        q = F.normalize(self._split(self.project(queries)), dim=-1)
        scale = self.log_scale.clamp(max=math.log(100.0)).exp()
        return torch.softmax(scale * (q @ k.transpose(-1, -2)), dim=-1)

    def forward(self, r: torch.Tensor, keys: torch.Tensor, queries: torch.Tensor) -> torch.Tensor:
        mixed = self.weights(keys, queries) @ self._split(self.values(r))  # (B, H, T, dim / H)
        return self.out(mixed.transpose(1, 2).flatten(2))


def make_aggregator(name: str, dim: int, key_dim: int, heads: int = 4) -> nn.Module:
    """The aggregator called ``name`` for representations of size ``dim`` and image features ``key_dim``."""
    if name in ("mean", "max"):
        return Pooling(dim, name)
    if name == "ba":
        return BayesianAggregation(dim)
    if name == "ca":
        return CrossAttention(key_dim, dim, heads)
    raise ValueError(f"unknown aggregator {name!r} (choose from: {', '.join(AGGREGATORS)})")
