"""Online self-adaptation (thesis Sec. 5.4.1, Eq. 5.1) and the query's segment.

In each reference the positive segment is the base segmentor's segment holding the reprojected
ground-truth centre, K t / t_z (the thesis' rule, ``centre``), or, by the pose alone too, the segment
whose back-projected points lie nearest the object's centre t (the median distance; ``nearest``: on
concave or occluded objects the centre's pixel often shows the floor behind or an occluder); its
other segments are negatives. A copy of the segmentor is trained
at inference with InfoNCE over cosine similarities at temperature tau: for each ordered pair (i, j)
of positives, l_ij = -log(exp(s_ij / tau) / (exp(s_ij / tau) + sum_n exp(s_in / tau))), summed over
the pairs; a representation is the mean of the adapted embeddings over its segment, recomputed every
iteration. It stops when the loss falls below ``stop_loss`` or after ``max_iterations``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor


def centre_pixels(K: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(M, 2) integer pixels (u, v) of the object centres t (M, 3) projected with K (M, 3, 3)."""
    uvw = np.einsum("mij,mj->mi", K, t)
    return np.round(uvw[:, :2] / uvw[:, 2:3]).astype(np.int64)


POSITIVE_RULES = ("centre", "nearest")


def positive_segments(segments: np.ndarray, K: np.ndarray, t: np.ndarray, rule: str = "centre",
                      xyz: np.ndarray | None = None) -> np.ndarray:
    """(M,) each reference's positive segment id, -1 for none. ``centre``: the segment holding the
    reprojected centre (none where it falls outside the image or on a pixel without depth);
    ``nearest``: the segment whose points, ``xyz`` (M, 3, H, W) camera-frame, have the smallest
    median distance to t (none where the object's centre is behind the camera)."""
    m, h, w = segments.shape
    out = np.full(m, -1, np.int64)
    if rule == "nearest":
        if xyz is None:
            raise ValueError("the nearest rule needs the references' camera-frame points")
        for i in np.flatnonzero(t[:, 2] > 0):
            distance = np.linalg.norm(xyz[i] - t[i][:, None, None], axis=0)
            ids = np.unique(segments[i][segments[i] >= 0])
            if len(ids):
                out[i] = ids[int(np.argmin([np.median(distance[segments[i] == c]) for c in ids]))]
        return out
    uv = centre_pixels(K, t)
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h) & (t[:, 2] > 0)
    for i in np.flatnonzero(inside):
        out[i] = segments[i, uv[i, 1], uv[i, 0]]
    return out


def segment_means(embeddings: Tensor, segments: Tensor) -> tuple[Tensor, Tensor]:
    """(B, D, H, W) embeddings and (B, H, W) ids (-1: none) -> (S, D) mean embedding of every
    (image, segment) pair and (S, 2) its (image, id)."""
    b, d = embeddings.shape[:2]
    ids = segments.flatten(1)
    count = int(ids.max()) + 2
    key = (torch.arange(b, device=ids.device)[:, None] * count + ids + 1).flatten()  # 0 per image: none
    x = embeddings.flatten(2).transpose(1, 2).reshape(-1, d)
    sums = torch.zeros(b * count, d, dtype=x.dtype, device=x.device).index_add_(0, key, x)
    n = torch.bincount(key, minlength=b * count)
    used = torch.nonzero((n > 0) & (torch.arange(b * count, device=ids.device) % count != 0)).squeeze(1)
    means = sums[used] / n[used, None]
    return means, torch.stack([used // count, used % count - 1], 1)


def info_nce(positives: Tensor, negatives: Tensor, tau: float) -> Tensor:
    """Eq. 5.1 summed over the ordered pairs of (P, D) positives, with (N, D) negatives."""
    p = F.normalize(positives, dim=1)
    n = F.normalize(negatives, dim=1)
    s_pp = p @ p.T / tau  # (P, P)
    s_pn = p @ n.T / tau  # (P, N)
    neg = torch.logsumexp(s_pn, 1, keepdim=True) if len(n) else torch.full_like(s_pp[:, :1], -torch.inf)
    l_ij = -(s_pp - torch.logaddexp(s_pp, neg.expand_as(s_pp)))
    off = ~torch.eye(len(p), dtype=torch.bool, device=p.device)
    return l_ij[off].sum()


@dataclass
class Adapted:
    target: Tensor  # (D,) r*: the normalised mean positive representation
    iterations: int
    loss: float  # the last iteration's


def adapt(net: torch.nn.Module, rgb: Tensor, xyz: Tensor, segments: Tensor, positive: np.ndarray,
          tau: float, lr: float, stop_loss: float, max_iterations: int, layers: str = "all") -> Adapted:
    """Train ``net`` (the copy, a `UCNSegmentor`) in place on the references (Eq. 5.1); r* from the
    adapted network. ``segments`` (M, h, w) base-segmentor ids at the network's resolution (the
    representations are means of its embeddings there), ``positive`` (M,) each reference's positive
    id (-1: none). ``layers``: ``all`` (the thesis) or ``head`` (the embedding head only, on
    the decoder features computed once: a CPU's budget). With fewer than two positives there is no
    pair: the copy stays the base segmentor."""
    if layers == "head":
        with torch.no_grad():
            features = net.features(rgb, xyz)
        params = list(net.head.parameters())

        def embed() -> Tensor:
            return net.embed(features)
    else:
        params = list(net.parameters())

        def embed() -> Tensor:
            return net.embed(net.features(rgb, xyz))
    opt = torch.optim.Adam(params, lr=lr)
    pos = torch.from_numpy(positive)
    has = pos >= 0
    loss_value, iterations = float("nan"), 0
    for iterations in range(1, max_iterations + 1):  # noqa: B007  (the count is reported)
        if int(has.sum()) < 2:
            iterations = 0
            break
        means, which = segment_means(embed(), segments)
        is_pos = which[:, 1] == pos[which[:, 0]]
        loss = info_nce(means[is_pos], means[~is_pos], tau)
        loss_value = float(loss.detach())
        if loss_value < stop_loss:
            break
        opt.zero_grad()
        loss.backward()
        opt.step()
    with torch.no_grad():
        means, which = segment_means(embed(), segments)
        is_pos = which[:, 1] == pos[which[:, 0]]
        chosen = means[is_pos] if bool(is_pos.any()) else means
        target = F.normalize(F.normalize(chosen, dim=1).mean(0), dim=0)
    return Adapted(target, iterations, loss_value)


@torch.no_grad()
def query_segment(embeddings: Tensor, segments: Tensor, target: Tensor) -> tuple[int, float]:
    """(id, top-1 / top-2 cosine ratio) of the query segment most similar to r*: (1, D, H, W) adapted
    embeddings, (1, H, W) base segments. -1 and 0 where the query has no segment."""
    means, which = segment_means(embeddings, segments)
    if len(means) == 0:
        return -1, 0.0
    sim = F.normalize(means, dim=1) @ target
    order = torch.argsort(sim, descending=True)
    top = float(sim[order[0]])
    ratio = top / float(sim[order[1]]) if len(order) > 1 and float(sim[order[1]]) > 0 else float("inf")
    return int(which[order[0], 1]), ratio
