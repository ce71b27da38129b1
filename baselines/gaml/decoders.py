"""Decoders of the meta-learner (Sec. 4.4.3-4.4.4) and of the context-free baseline.

Widths follow Table 4.7 (``hidden`` = 128 there). Keypoint decoders take the features of the
selected seed points as rows (R, F) with the task of each row (R,), and return offsets (R, 9, 3) in
metres (the networks work in units of ``length_scale``):

- `SegDecoder`: g_S(x ⊕ z_seg) -> one logit (Eq. 4.4). Table 4.7 ends in 2 units (a 2-class
  softmax); one logit under a sigmoid is the same model (softmax over two logits is the sigmoid
  of their difference) with one redundant output less. ``z_dim = 0`` drops z (the baseline).
- `MLPOffsets` (``vanilla-ml``): g_K(x ⊕ z_kp^u) -> offset_u (Eq. 4.5), the GNN's layers in a
  row without the graph (FC x5 of ``hidden``, FC 3), so the two decoders differ only in the graph.
- `GraphOffsets` (``gaml``): Eq. 4.8-4.9, alpha^{u,v} = f_l(x ⊕ z_kp^v, p_u - p_v) over v in N(u),
  offset_u = f_g(max_v alpha^{u,v}); f_l three FC layers of ``hidden`` (ReLU after each, so the
  messages are >= 0), f_g FC, FC, FC 3 (Table 4.7). N(u) is u itself and its k nearest keypoints
  (Eq. 4.7: "the neighbor set of keypoint u including u itself"), so node u always hears its own
  z_kp^u; k = 8 (Sec. 4.5.3) makes the graph complete, k = 3 is the ablation of Table 4.8.
  Relative positions p_u - p_v are canonical (object frame), divided by ``length_scale``.
- `DirectOffsets` (``ffb6d-lite``): no z, so nothing tells the keypoints apart but the output:
  one MLP (FC x5 of ``hidden``) to 9 x 3 offsets per point, as FFB6D's keypoint head.
"""

from __future__ import annotations

import torch
from torch import nn

from baselines.api import KEYPOINTS
from baselines.gaml.layers import JoinedLinear, mlp


class SegDecoder(nn.Module):
    """Target features (B, T, M, F) and z_seg (B, Z) -> logits (B, T, M). Eq. 4.4."""

    def __init__(self, feature_dim: int, z_dim: int, hidden: int = 128) -> None:
        super().__init__()
        self.first = JoinedLinear([feature_dim] + ([z_dim] if z_dim else []), hidden)
        self.rest = mlp([hidden, hidden, 1])

    def forward(self, features: torch.Tensor, z_seg: torch.Tensor | None) -> torch.Tensor:
        h = self.first(features) if z_seg is None else self.first(features, z_seg[:, None, None])
        return self.rest(h.relu_())[..., 0]


def keypoint_graph(keypoints: torch.Tensor, k: int) -> torch.Tensor:
    """Indices (B, U, k) of each keypoint's k nearest other keypoints by canonical position, nearest
    first; self excluded (Fig. 4.4). Keypoints (B, U, 3), 1 <= k < U."""
    u = keypoints.shape[-2]
    if not 1 <= k < u:
        raise ValueError(f"a keypoint has 1 to {u - 1} neighbours, got k={k}")
    distance = torch.cdist(keypoints, keypoints)
    distance = distance.masked_fill(torch.eye(u, dtype=torch.bool, device=keypoints.device), float("inf"))
    return distance.topk(k, dim=-1, largest=False).indices


class MLPOffsets(nn.Module):
    """vanilla-ml: rows (R, F), task (R,), z_kp (B, 9, Z) -> offsets (R, 9, 3). Eq. 4.5."""

    def __init__(self, feature_dim: int, z_dim: int, hidden: int = 128, length_scale: float = 0.1) -> None:
        super().__init__()
        self.first = JoinedLinear([feature_dim, z_dim], hidden)
        self.rest = mlp([hidden] * 5 + [3])
        self.length_scale = length_scale

    def forward(self, x: torch.Tensor, task: torch.Tensor, z_kp: torch.Tensor,
                keypoints: torch.Tensor) -> torch.Tensor:
        h = self.first.project(0, x)[:, None] + self.first.project(1, z_kp)[task]
        return self.rest(h.relu_()) * self.length_scale


class GraphOffsets(nn.Module):
    """gaml: rows (R, F), task (R,), z_kp (B, 9, Z), canonical keypoints (B, 9, 3) -> offsets (R, 9, 3).
    Eq. 4.7-4.9."""

    def __init__(self, feature_dim: int, z_dim: int, hidden: int = 128, neighbours: int = 8,
                 length_scale: float = 0.1) -> None:
        super().__init__()
        if not 1 <= neighbours < KEYPOINTS:
            raise ValueError(f"neighbours must be in 1..{KEYPOINTS - 1}, got {neighbours}")
        self.first = JoinedLinear([feature_dim, z_dim, 3], hidden)  # (x ⊕ z_kp^v, p_u - p_v)
        self.local = mlp([hidden, hidden, hidden], out_relu=True)  # the rest of f_l
        self.glob = mlp([hidden, hidden, hidden, 3])  # f_g
        self.neighbours = neighbours
        self.length_scale = length_scale

    def forward(self, x: torch.Tensor, task: torch.Tensor, z_kp: torch.Tensor,
                keypoints: torch.Tensor) -> torch.Tensor:
        b, u = keypoints.shape[:2]
        rows = torch.arange(u, device=keypoints.device).view(1, u, 1).expand(b, u, 1)
        nbr = torch.cat([rows, keypoint_graph(keypoints, self.neighbours)], -1)  # N(u) = u + k nearest
        batch = torch.arange(b, device=keypoints.device).view(b, 1, 1)
        relative = (keypoints[:, :, None] - keypoints[batch, nbr]) / self.length_scale  # (B, 9, k+1, 3)
        z_v = self.first.project(1, z_kp)[batch, nbr]  # (B, 9, k+1, H)
        edge = z_v + self.first.project(2, relative)
        h = self.first.project(0, x)[:, None, None] + edge[task]  # (R, 9, k+1, H)
        messages = self.local(h.relu_())
        return self.glob(messages.amax(2)) * self.length_scale


class DirectOffsets(nn.Module):
    """ffb6d-lite: rows (R, F) -> offsets (R, 9, 3), no latent, no graph (task, z, keypoints unused)."""

    def __init__(self, feature_dim: int, hidden: int = 128, length_scale: float = 0.1) -> None:
        super().__init__()
        self.net = mlp([feature_dim] + [hidden] * 5 + [3 * KEYPOINTS])
        self.length_scale = length_scale

    def forward(self, x: torch.Tensor, task: torch.Tensor, z_kp: torch.Tensor | None,
                keypoints: torch.Tensor) -> torch.Tensor:
        return self.net(x).unflatten(-1, (KEYPOINTS, 3)) * self.length_scale
