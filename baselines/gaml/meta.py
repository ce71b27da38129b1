"""The CNP meta-learner's encoder and aggregation (Sec. 4.4.3, Eq. 4.1-4.3).

For every context seed point i and keypoint u, r_i^u = h(x_i ⊕ y_i^u) with the label
y_i^u = (offset from the point to keypoint u, seg) (Eq. 4.1); z_kp^u = max_i r_i^u over all the
points of all K context images of a task (Eq. 4.2), z_seg = max_u z_kp^u (Eq. 4.3). h is four FC
layers of ``hidden`` units, ReLU after each (Table 4.7), so r >= 0.

Choices where the thesis is silent:

- A point off the queried object gets the offset label 0, as FFB6D's training labels (its
  ``kp_targ_ofst`` is filled only on the object's points): the offset from a background point to
  the queried object's keypoint says nothing about the object. Such a point's label is then
  (0, 0, 0, 0) for every u, so h runs on it once instead of nine times, which is exact and saves
  most of the encoder's work (most seed points are background).
- Offsets enter divided by ``length_scale``.
"""

from __future__ import annotations

import torch
from torch import nn

from baselines.api import KEYPOINTS
from baselines.gaml.layers import JoinedLinear, mlp


class ContextEncoder(nn.Module):
    """Context features (B, K, M, F), offsets (B, K, M, 9, 3), seg (B, K, M) -> z_kp (B, 9, hidden)."""

    def __init__(self, feature_dim: int, hidden: int = 128, length_scale: float = 0.1) -> None:
        super().__init__()
        self.first = JoinedLinear([feature_dim, 4], hidden)  # x ⊕ (offset_u, seg)
        self.rest = mlp([hidden, hidden, hidden, hidden], out_relu=True)
        self.length_scale = length_scale
        self.dim = hidden

    def forward(self, features: torch.Tensor, offsets: torch.Tensor, seg: torch.Tensor) -> torch.Tensor:
        b = features.shape[0]
        task = torch.arange(b, device=features.device).view(b, 1, 1).expand(seg.shape)
        on = seg > 0.5
        x = self.first.project(0, features)  # (B, K, M, H), with the bias
        # on the object: nine labels per point
        offsets_on = offsets[on] / self.length_scale  # (R_on, 9, 3)
        label = torch.cat([offsets_on, offsets_on.new_ones(*offsets_on.shape[:2], 1)], -1)
        r_on = self.rest((x[on][:, None] + self.first.project(1, label)).relu_())  # (R_on, 9, H)
        # off the object: one label, (0, 0, 0, 0), whose projection is 0
        r_off = self.rest(x[~on].relu_())  # (R_off, H)
        # r >= 0, so 0 is the identity of max (and the latent of a task with no points of a kind)
        z_on = r_on.new_zeros(b, KEYPOINTS, self.dim).scatter_reduce(
            0, task[on].view(-1, 1, 1).expand_as(r_on), r_on, "amax")
        z_off = r_off.new_zeros(b, self.dim).scatter_reduce(
            0, task[~on].view(-1, 1).expand_as(r_off), r_off, "amax")
        return torch.maximum(z_on, z_off[:, None])


def segmentation_latent(z_kp: torch.Tensor) -> torch.Tensor:
    """Eq. 4.3: z_seg = max over the keypoints of z_kp^u, (B, 9, Z) -> (B, Z)."""
    return z_kp.amax(1)
