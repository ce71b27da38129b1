"""Slot initialisations (thesis Sec. 6.2 and 6.4.3): the hosts' random one and the clustering ones.

Each maps per-pixel features (B, N, D) to initial slot vectors (B, S, out) and a validity mask
(B, S); ``out`` is the slot size (Slot Attention) or twice the latent size (IODINE's posterior
mean and log-variance). S is K, or the test-time slot count where the init can take one
(``slots``), or for mean-shift the clusters found in each image (padded to the batch's most).

- ``random``: the host's own start. Slot Attention: K draws of a Gaussian with a learnt mean and
  scale; IODINE: its learnt initial posterior parameters, the same for every slot (its sampling
  tells them apart).
- ``kmeans``: M = 2K k-means centres, flattened, one MLP to the K slots (Large MLPs). Its input
  size fixes M and K: it cannot take another slot count at test time.
- ``kmeans-direct``: M = K centres are the slots (Slot Attention only: nothing maps a centre to
  IODINE's two Gaussian parameters). ``kmeans-shared``: M = K, one MLP shared by the slots.
- ``pw`` (Pseudoweights): M = 2K centres; slot k's sine-cosine code p_k (Eq. 6.1) beside each
  centre, an MLP to weights w (K, M, D) softmaxed over the centres (Eq. 6.2), slot k the weighted
  sum of the centres (Eq. 6.3); for IODINE a linear map to its parameters after it.
- ``meanshift`` / ``meanshift-direct``: mean-shift from ``seeds`` (20) starts with bandwidth sigma,
  modes within epsilon merged (connected components); each cluster one slot through a shared MLP,
  or as it is. The slot count varies per image.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn

from baselines.slots.clustering import kmeans, mean_shift
from baselines.slots.networks import mlp

INITS = ("random", "kmeans", "kmeans-direct", "kmeans-shared", "pw", "meanshift", "meanshift-direct")
DIRECT = ("kmeans-direct", "meanshift-direct")  # centres as slots: no map to IODINE's parameters
FIXED_COUNT = ("kmeans",)  # the slot count is in the weights: no other count at test time


def slot_codes(k: int, d: int, device: torch.device | str = "cpu") -> Tensor:
    """(k, d) Eq. 6.1: slot j = 1..k coded (sin(pi j / D'), cos(pi j / D'), sin(2 pi j / D'), ...,
    cos(pi j)) with D' = d / 2 (d even)."""
    half = d // 2
    j = torch.arange(1, k + 1, device=device, dtype=torch.float32)[:, None]
    freq = torch.arange(1, half + 1, device=device, dtype=torch.float32) * math.pi / half
    return torch.stack([torch.sin(j * freq), torch.cos(j * freq)], -1).flatten(1)


class SlotInit(nn.Module):
    """Base: ``forward(features, slots)`` -> (initial slots (B, S, out), valid (B, S))."""

    def __init__(self, slots: int, dim: int, out: int) -> None:
        super().__init__()
        self.slots, self.dim, self.out = slots, dim, out

    def count(self, slots: int | None) -> int:
        return self.slots if slots is None else slots

    @staticmethod
    def all_valid(z: Tensor) -> tuple[Tensor, Tensor]:
        return z, torch.ones(z.shape[:2], dtype=torch.bool, device=z.device)


class RandomInit(SlotInit):
    def __init__(self, slots: int, dim: int, out: int, sample: bool) -> None:
        super().__init__(slots, dim, out)
        self.sample = sample
        if sample:  # Slot Attention: slots ~ N(mu, sigma^2), mu and sigma learnt
            self.mu = nn.Parameter(torch.randn(out) * out**-0.5)
            self.log_sigma = nn.Parameter(torch.zeros(out))
        else:  # IODINE's lambda_0: the posterior parameters themselves, one vector for every slot
            self.mu = nn.Parameter(torch.zeros(out))

    def forward(self, features: Tensor, slots: int | None = None) -> tuple[Tensor, Tensor]:
        shape = (features.shape[0], self.count(slots), self.out)
        z = self.mu.expand(shape)
        if self.sample:
            z = z + self.log_sigma.exp() * torch.randn(shape, device=features.device, dtype=z.dtype)
        return self.all_valid(z)


class KMeansInit(SlotInit):
    """``kmeans`` (flat MLP over M = 2K centres), ``kmeans-shared`` and ``kmeans-direct`` (M = K)."""

    def __init__(self, slots: int, dim: int, out: int, hidden: int, mapping: str) -> None:
        super().__init__(slots, dim, out)
        self.mapping = mapping
        if mapping == "flat":
            self.map = mlp(2 * slots * dim, hidden, slots * out)
        elif mapping == "shared":
            self.map = mlp(dim, hidden, out)
        elif out != dim:
            raise ValueError(f"direct k-means slots are the {dim}-d centres; this host needs {out}-d slots")

    def forward(self, features: Tensor, slots: int | None = None) -> tuple[Tensor, Tensor]:
        if self.mapping == "flat":  # the weights fix M and K
            centres = kmeans(features, 2 * self.slots)
            return self.all_valid(self.map(centres.flatten(1)).reshape(len(features), self.slots, self.out))
        centres = kmeans(features, self.count(slots))
        return self.all_valid(centres if self.mapping == "direct" else self.map(centres))


class PseudoweightsInit(SlotInit):
    def __init__(self, slots: int, dim: int, out: int, hidden: int) -> None:
        super().__init__(slots, dim, out)
        if dim % 2:
            raise ValueError(f"pseudoweights' sine-cosine codes need an even feature size, got {dim}")
        self.weights = mlp(2 * dim, hidden, dim)
        self.project = nn.Identity() if out == dim else nn.Linear(dim, out)

    def forward(self, features: Tensor, slots: int | None = None) -> tuple[Tensor, Tensor]:
        k = self.count(slots)
        centres = kmeans(features, 2 * k)  # (B, M, D)
        b, m, d = centres.shape
        codes = slot_codes(k, d, features.device).to(centres.dtype)
        pairs = torch.cat([centres[:, None].expand(b, k, m, d), codes[None, :, None].expand(b, k, m, d)], -1)
        w = torch.softmax(self.weights(pairs), dim=2)  # (B, K, M, D), Eq. 6.2: over the centres
        z = (w * centres[:, None]).sum(2)  # Eq. 6.3
        return self.all_valid(self.project(z))


class MeanShiftInit(SlotInit):
    def __init__(
        self,
        slots: int,
        dim: int,
        out: int,
        hidden: int,
        direct: bool,
        seeds: int,
        sigma: float,
        epsilon: float,
    ) -> None:
        super().__init__(slots, dim, out)
        if direct and out != dim:
            raise ValueError(
                f"direct mean-shift slots are the {dim}-d centres; this host needs {out}-d slots"
            )
        self.map = nn.Identity() if direct else mlp(dim, hidden, out)
        self.seeds, self.sigma, self.epsilon = seeds, sigma, epsilon

    def forward(self, features: Tensor, slots: int | None = None) -> tuple[Tensor, Tensor]:
        centres, valid = mean_shift(features, self.seeds, self.sigma, self.epsilon)
        return self.map(centres), valid


def build(
    name: str,
    slots: int,
    dim: int,
    out: int,
    hidden: int,
    host_samples: bool,
    seeds: int = 20,
    sigma: float = 1.0,
    epsilon: float = 1.0,
) -> SlotInit:
    """The init ``name`` for K = ``slots`` slots over ``dim``-d features, giving ``out``-d slot vectors.
    ``host_samples``: the random init draws slots (Slot Attention) rather than giving IODINE's lambda_0."""
    if name == "random":
        return RandomInit(slots, dim, out, sample=host_samples)
    if name.startswith("kmeans"):
        mapping = {"kmeans": "flat", "kmeans-shared": "shared", "kmeans-direct": "direct"}[name]
        return KMeansInit(slots, dim, out, hidden, mapping)
    if name == "pw":
        return PseudoweightsInit(slots, dim, out, hidden)
    if name in ("meanshift", "meanshift-direct"):
        return MeanShiftInit(slots, dim, out, hidden, name == "meanshift-direct", seeds, sigma, epsilon)
    raise ValueError(f"unknown slot init {name!r} (choose from: {', '.join(INITS)})")
