"""Mean-shift voting for keypoints (Sec. 4.4.3, "Pose Fitting"; Kobayashi and Otsu, 2010).

As FFB6D's ``MeanShiftTorch``: every seed climbs the kernel density of the weighted candidates
(point + predicted offset) by mean-shift steps, and the mode with the most support wins. Batched
over images and keypoints with no loop over points. Choices:

- Candidates of weight 0 are dropped first (padded to the image with most candidates), so the work
  scales with the points segmented as the object, not with all seed points.
- Seeds: the ``seeds`` candidates of largest weight (all of them when there are fewer), not every
  candidate as FFB6D does, which bounds the work at (..., seeds, P) instead of (..., P, P).
- At most ``steps`` steps, stopping early once no seed moves more than 0.01 bandwidth (with
  the default bandwidth of 0.1 diameter, 0.001 diameter: far below the ADD-0.1d threshold).
- Support of a mode: its weighted kernel density. A seed with no weighted candidate in reach
  stays where it is and has support 0, so it never wins while any other seed has support.
- Kernels: ``gaussian`` exp(-d^2 / (2 h^2)) or ``flat`` [d < h].
- Distances come from |a|^2 + |b|^2 - 2 a.b (one matrix product) on candidates centred on their
  weighted mean: centred, the shortcut keeps sub-millimetre precision that it would lose on points
  half a metre from the camera.
"""

from __future__ import annotations

import torch

KERNELS = ("gaussian", "flat")


def _kernel(squared: torch.Tensor, bandwidth: torch.Tensor, kernel: str) -> torch.Tensor:
    if kernel == "gaussian":
        return torch.exp(-0.5 * squared / bandwidth**2)
    if kernel == "flat":
        return (squared < bandwidth**2).to(squared.dtype)
    raise ValueError(f"unknown kernel {kernel!r} (choose from: {', '.join(KERNELS)})")


def _squared_distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """(..., S, 3), (..., P, 3) -> (..., S, P)."""
    ab = a @ b.transpose(-1, -2)
    return ((a * a).sum(-1)[..., :, None] + (b * b).sum(-1)[..., None, :] - 2 * ab).clamp_min(0)


def _density(modes: torch.Tensor, candidates: torch.Tensor, weights: torch.Tensor, h: torch.Tensor,
             kernel: str) -> torch.Tensor:
    """Weighted kernel values (..., S, P) of every candidate around every mode."""
    return _kernel(_squared_distance(modes, candidates), h, kernel) * weights[..., None, :]


def mean_shift(candidates: torch.Tensor, weights: torch.Tensor, bandwidth: float | torch.Tensor,
               kernel: str = "gaussian", seeds: int = 32, steps: int = 20) -> torch.Tensor:
    """The strongest mode (..., 3) of weighted candidates (..., P, 3), weights (..., P) >= 0.

    ``bandwidth``: a number or a tensor broadcastable to the batch shape (...).
    """
    if kernel not in KERNELS:
        raise ValueError(f"unknown kernel {kernel!r} (choose from: {', '.join(KERNELS)})")
    bandwidth = torch.as_tensor(bandwidth, dtype=candidates.dtype, device=candidates.device)
    h = bandwidth.expand(candidates.shape[:-2])[..., None, None]  # (..., 1, 1)
    # only candidates with weight count: keep the heaviest, as many as the image with most of them
    keep = max(int((weights > 0).sum(-1).max()), 1)
    order = weights.topk(keep, dim=-1).indices  # heaviest first
    weights = weights.gather(-1, order)
    candidates = candidates.gather(-2, order[..., None].expand(*order.shape, 3))
    total = weights.sum(-1, keepdim=True)
    centre = (weights[..., None] * candidates).sum(-2, keepdim=True) / total[..., None].clamp_min(1e-30)
    points = candidates - centre
    modes = points[..., :seeds, :]  # (..., S, 3), the heaviest candidates
    for _ in range(steps):
        k = _density(modes, points, weights, h, kernel)
        mass = k.sum(-1, keepdim=True)
        moved = torch.where(mass > 0, (k @ points) / mass.clamp_min(1e-30), modes)
        shift = (moved - modes).norm(dim=-1) / h[..., 0]
        modes = moved
        if float(shift.max()) < 1e-2:
            break
    support = _density(modes, points, weights, h, kernel).sum(-1)  # (..., S)
    best = support.argmax(-1)
    return modes.gather(-2, best[..., None, None].expand(*best.shape, 1, 3))[..., 0, :] + centre[..., 0, :]
