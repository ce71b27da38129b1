"""Instances from unit embeddings by von Mises-Fisher mean-shift (Kobayashi and Otsu, 2010), as UCN
clusters its embeddings: seeds move to the kernel-weighted mean direction, exp(kappa x.y), of the
pixels; seeds that meet (cosine above ``merge``) are one mode (scipy's connected components); each
pixel joins its most similar mode, and a mode with fewer than ``min_pixels`` pixels gives them to
the next most similar one.
"""

from __future__ import annotations

import numpy as np
import torch
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components


@torch.no_grad()
def vmf_mean_shift(embeddings: torch.Tensor, valid: torch.Tensor, kappa: float = 20.0, seeds: int = 64,
                   iterations: int = 10, merge: float = 0.9, min_pixels: int = 20,
                   generator: torch.Generator | None = None) -> np.ndarray:
    """(D, H, W) unit embeddings and (H, W) bool ``valid`` -> (H, W) int64 instance ids 0..C-1, -1
    where not valid. Seeds are drawn from the valid pixels by ``generator`` (fixed: seed 0)."""
    d, h, w = embeddings.shape
    flat = embeddings.flatten(1).T.float()  # (HW, D)
    where = torch.nonzero(valid.flatten()).squeeze(1)
    out = np.full(h * w, -1, np.int64)
    if len(where) == 0:
        return out.reshape(h, w)
    x = flat[where]
    gen = generator or torch.Generator().manual_seed(0)
    pick = torch.randperm(len(x), generator=gen)[:seeds]
    modes = x[pick]
    for _ in range(iterations):
        weights = torch.exp(kappa * (modes @ x.T - 1))  # (S, N), shifted for range
        modes = torch.nn.functional.normalize(weights @ x, dim=1)
    close = (modes @ modes.T).numpy() > merge
    count, group = connected_components(csr_matrix(close), directed=False)
    centres = torch.nn.functional.normalize(
        torch.zeros(count, d).index_add_(0, torch.from_numpy(group), modes), dim=1)
    similarity = x @ centres.T  # (N, C)
    labels = similarity.argmax(1)
    sizes = torch.bincount(labels, minlength=count)
    keep = sizes >= min(min_pixels, int(sizes.max()))
    similarity[:, ~keep] = -2.0
    labels = similarity.argmax(1)
    _, labels = torch.unique(labels, return_inverse=True)  # 0..C'-1
    out[where.numpy()] = labels.numpy()
    return out.reshape(h, w)
