"""Batched k-means and mean-shift over per-pixel features, in torch (they run inside training).

Both take features (B, N, D), one row of N pixel features per image, and run every image of the
batch at once. The iterations run without gradient; the centres they return are one more,
differentiable, update from the converged assignment (k-means: the mean of each cluster's
features; mean-shift: one kernel-weighted mean), so the encoder learns through them without the
unrolled iterations' memory (thesis Sec. 6.4.5: unrolled mean-shift did not fit beside uORF).

- `kmeans` (thesis Algorithm 1): k-means++ farthest-point start (the first centre a random
  pixel, every next one the pixel farthest from the centres so far), Lloyd iterations until no
  centre moves more than ``tolerance``, and a cluster that loses all its pixels re-initialised at
  the pixel farthest from every centre, so that exactly M centres come out.
- `mean_shift` (thesis Algorithm 2): ``seeds`` starting points (farthest-point, as above) moved by
  the Gaussian-kernel mean ``x <- sum_n p(n | x) x_n`` with ``p(n | x)`` the softmax of
  ``-0.5 ||x - x_n||^2 / sigma^2``, then merged by connected components: modes closer than
  ``epsilon`` are one cluster, whose centre is the mean of its modes. The number of clusters varies
  per image (1 .. seeds); centres come back padded to the batch's largest count, with a validity mask.
"""

from __future__ import annotations

import torch
from torch import Tensor

from baselines.api import float32


def _squared_distances(x: Tensor, c: Tensor) -> Tensor:
    """(B, N, D), (B, M, D) -> (B, N, M) squared Euclidean distances, clamped at 0.

    Written for memory, which mean-shift's seeds x pixels matrices dominate: the norms by a reduction
    (``x.pow(2).sum(-1)`` made a (B, N, D) temporary) and the sum in place on the product, so that
    at most two (B, N, M) tensors are alive (`mvbench perf --case slots`: mean-shift, 20 seeds, 256
    px, 13.3 -> 10.3 MiB per image)."""
    d = (x @ c.transpose(1, 2)).mul_(-2)  # the product is not saved for its backward: in place is safe
    d = d.add_(torch.linalg.vector_norm(x, dim=-1).square()[..., None])
    d = d.add_(torch.linalg.vector_norm(c, dim=-1).square()[:, None])
    return d.clamp_min(0)  # not in place: its backward needs the unclamped values


def farthest_points(x: Tensor, m: int, generator: torch.Generator | None = None) -> Tensor:
    """(B, m) pixel indices: a random first pixel, then each time the pixel farthest from those chosen."""
    b, n, _ = x.shape
    first = torch.randint(n, (b,), generator=generator, device="cpu").to(x.device)
    chosen = [first]
    nearest = _squared_distances(x, x[torch.arange(b), first][:, None])[..., 0]  # (B, N)
    for _ in range(1, m):
        nxt = nearest.argmax(1)
        chosen.append(nxt)
        nearest = torch.minimum(nearest, _squared_distances(x, x[torch.arange(b), nxt][:, None])[..., 0])
    return torch.stack(chosen, 1)


def _gather(x: Tensor, index: Tensor) -> Tensor:
    """(B, N, D), (B, M) -> (B, M, D)."""
    return torch.gather(x, 1, index[..., None].expand(-1, -1, x.shape[-1]))


@float32  # distances by a matrix product: bfloat16 would merge nearby centres
def kmeans(
    x: Tensor, m: int, iterations: int = 20, tolerance: float = 1e-4, generator: torch.Generator | None = None
) -> Tensor:
    """(B, N, D) features -> (B, m, D) centres; every cluster keeps at least one pixel."""
    if m > x.shape[1]:
        raise ValueError(f"k-means with {m} centres needs at least {m} pixels, got {x.shape[1]}")
    with torch.no_grad():
        data = x.detach().float()
        centres = _gather(data, farthest_points(data, m, generator))
        for _ in range(iterations):
            assign = _squared_distances(data, centres).argmin(-1)  # (B, N)
            assign = _revive_empty(data, centres, assign, m)
            new = _cluster_means(data, assign, m)
            moved = (new - centres).norm(dim=-1).max()
            centres = new
            if moved <= tolerance:
                break
        assign = _revive_empty(data, centres, _squared_distances(data, centres).argmin(-1), m)
    return _cluster_means(x, assign, m)


def _cluster_means(x: Tensor, assign: Tensor, m: int) -> Tensor:
    """(B, N, D), (B, N) cluster of each pixel -> (B, m, D) the clusters' means (differentiable in x)."""
    sums = x.new_zeros(x.shape[0], m, x.shape[-1]).scatter_add(1, assign[..., None].expand_as(x), x)
    return sums / _counts(assign, m).clamp_min(1)[..., None].to(x.dtype)


def _revive_empty(x: Tensor, centres: Tensor, assign: Tensor, m: int) -> Tensor:
    """``assign`` with each empty cluster given the pixel farthest from its nearest centre (Algorithm 1's
    cluster-dying prevention: the k-means++ re-initialisation), one empty cluster at a time."""
    b = torch.arange(x.shape[0], device=x.device)
    counts = _counts(assign, m)
    if bool((counts > 0).all()):
        return assign
    nearest = _squared_distances(x, centres).gather(-1, assign[..., None])[..., 0]  # (B, N)
    assign = assign.clone()
    for j in range(m):
        empty = counts[:, j] == 0  # (B,)
        if not empty.any():
            continue
        # a pixel that is the only member of its own cluster must stay there
        alone = counts.gather(1, assign) <= 1
        far = nearest.masked_fill(alone, -1).argmax(1)
        assign[b[empty], far[empty]] = j
        nearest[b[empty], far[empty]] = 0  # it is its cluster's centre now
        counts = _counts(assign, m)
    return assign


def _counts(assign: Tensor, m: int) -> Tensor:
    """(B, N) cluster of each pixel -> (B, m) pixels per cluster."""
    ones = torch.ones_like(assign)
    return torch.zeros(assign.shape[0], m, dtype=assign.dtype, device=assign.device).scatter_add_(
        1, assign, ones
    )


@float32
def mean_shift(
    x: Tensor,
    seeds: int,
    sigma: float,
    epsilon: float,
    iterations: int = 30,
    tolerance: float = 1e-4,
    generator: torch.Generator | None = None,
) -> tuple[Tensor, Tensor]:
    """(B, N, D) features -> (centres (B, S, D), valid (B, S) bool), S <= ``seeds`` the largest
    cluster count of the batch: the first ``count`` centres of each image are its clusters (in order
    of their first seed), the rest zeros."""
    seeds = min(seeds, x.shape[1])
    with torch.no_grad():
        data = x.detach().float()
        points = _gather(data, farthest_points(data, seeds, generator))
        for _ in range(iterations):
            new = _shift(data, points, sigma)
            moved = (new - points).norm(dim=-1).max()
            points = new
            if moved <= tolerance:
                break
        labels = connected_components(points, epsilon)  # (B, seeds), label = smallest member index
    modes = _shift(x, points, sigma)  # one differentiable step from the converged modes
    return merge(modes, labels)


def _shift(x: Tensor, points: Tensor, sigma: float) -> Tensor:
    """One mean-shift step of every point: its Gaussian-kernel weighted mean of the features."""
    logits = -0.5 * _squared_distances(points, x) / sigma**2  # (B, S, N)
    return torch.softmax(logits, -1) @ x


def connected_components(points: Tensor, epsilon: float) -> Tensor:
    """(B, S, D) -> (B, S) component label of each point: the smallest index of the points it is
    joined to by a chain of steps shorter than ``epsilon``."""
    s = points.shape[1]
    reach = torch.cdist(points, points) < epsilon  # (B, S, S), reflexive and symmetric
    for _ in range(max(1, (s - 1).bit_length())):  # squaring doubles the chain length each time
        reach = (reach.float() @ reach.float()) > 0
    index = torch.arange(s, device=points.device).expand_as(reach)
    return torch.where(reach, index, s).min(-1).values


def merge(points: Tensor, labels: Tensor) -> tuple[Tensor, Tensor]:
    """Mean of the points of each component, the components packed to the front in label order."""
    b, s, _ = points.shape
    roots = labels == torch.arange(s, device=points.device)  # (B, S): a component's first point
    slot = roots.long().cumsum(1) - 1  # the packed position of each root
    target = slot.gather(1, labels)  # (B, S): the packed position of each point's component
    onehot = torch.nn.functional.one_hot(target, s).to(points.dtype)  # (B, S, S)
    counts = onehot.sum(1)  # (B, S)
    centres = onehot.transpose(1, 2) @ points / counts.clamp_min(1)[..., None]
    used = max(1, int((counts > 0).sum(1).max()))  # no slot past the batch's largest count
    return centres[:, :used], counts[:, :used] > 0
