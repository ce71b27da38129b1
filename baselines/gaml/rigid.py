"""Least-squares rigid fitting (Eq. 4.6; Arun et al., 1987; Umeyama, 1991 without scale).

min over R in SO(3), t of sum_i w_i ||q_i - (R p_i + t)||^2: centre both sets on their weighted
means, H = sum_i w_i (p_i - p̄)(q_i - q̄)^T = U S V^T, R = V diag(1, 1, d) U^T with
d = sign(det(V U^T)), t = q̄ - R p̄. The d term makes R a rotation where the unconstrained optimum
is a reflection (noisy or near-planar points); batched over leading dimensions.
"""

from __future__ import annotations

import torch


def rigid_fit(source: torch.Tensor, target: torch.Tensor, weights: torch.Tensor | None = None
              ) -> tuple[torch.Tensor, torch.Tensor]:
    """R (..., 3, 3) and t (..., 3) that map source points (..., N, 3) onto target (..., N, 3)."""
    if weights is None:
        weights = source.new_ones(source.shape[:-1])
    w = weights / weights.sum(-1, keepdim=True).clamp_min(1e-12)
    p_mean = (w[..., None] * source).sum(-2)
    q_mean = (w[..., None] * target).sum(-2)
    p, q = source - p_mean[..., None, :], target - q_mean[..., None, :]
    h = (w[..., None] * p).transpose(-1, -2) @ q  # (..., 3, 3)
    u, _, vt = torch.linalg.svd(h)
    v = vt.transpose(-1, -2)
    d = torch.sign(torch.linalg.det(v @ u.transpose(-1, -2)))
    d = torch.where(d == 0, torch.ones_like(d), d)
    correction = torch.diag_embed(torch.stack([torch.ones_like(d), torch.ones_like(d), d], -1))
    rotation = v @ correction @ u.transpose(-1, -2)
    return rotation, q_mean - (rotation @ p_mean[..., None])[..., 0]
