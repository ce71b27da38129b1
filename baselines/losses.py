"""Training losses of the thesis' chapter 3 and how each label kind enters and leaves a network.

A `LabelHead` is chosen by ``TaskSpec.label_kind``: it encodes labels as network inputs, says how
many outputs the network needs, computes the training loss on raw outputs and converts raw
outputs back to labels in the dataset's units. Kinds and losses:

- ``vector`` (Distractor pixels, Pascal1D): MSE on labels divided by a scale (e.g. the image side).
- ``angle`` (ShapeNet1D): the network predicts (cos, sin); the cosine-sine loss (Eq. 3.3); the
  prediction is atan2 mapped into [0, period).
- ``quaternion`` (ShapeNet2D): the sign-invariant quaternion loss (Eq. 3.6) on the normalised
  output; the prediction is the unit quaternion.
- ``binary`` (grasp outcomes): binary cross-entropy on a logit; the prediction is the probability.

`nt_xent` is the contrastive loss of FCL (Eq. 3.1-3.2, SimCLR's NT-Xent).

Losses and decoding run in float32 under a bfloat16 method (`baselines.api.float32`).
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F

from baselines.api import TaskSpec, float32

_EPS = 1e-12


def cos_sin_loss(out: torch.Tensor, angle: torch.Tensor) -> torch.Tensor:
    """Eq. 3.3 per angle: |c - cos y*|^2 + |s - sin y*|^2 for outputs (..., D, 2) = (c, s), angles (..., D).

    The outputs are not projected onto the unit circle (as in the authors' code): on the circle
    this is exactly Eq. 3.3 with y = atan2(s, c), and off it the loss stays smooth, with no
    singularity at the origin. Returns the per-angle loss, shape (..., D).
    """
    target = torch.stack([torch.cos(angle), torch.sin(angle)], dim=-1)
    return ((out - target) ** 2).sum(-1)


def quaternion_loss(out: torch.Tensor, q_true: torch.Tensor) -> torch.Tensor:
    """Eq. 3.6: min(||q* - q/||q|| ||, ||q* + q/||q|| ||) per sample, shapes (..., 4) -> (...).

    Euclidean norms, as `benchmarks.metrics.angles.quaternion_loss` (the authors' code uses L1).
    """
    unit = out / out.norm(dim=-1, keepdim=True).clamp_min(_EPS)
    minus = ((q_true - unit) ** 2).sum(-1).clamp_min(_EPS).sqrt()
    plus = ((q_true + unit) ** 2).sum(-1).clamp_min(_EPS).sqrt()
    return torch.minimum(minus, plus)


@float32
def nt_xent(a: torch.Tensor, b: torch.Tensor, temperature: float) -> torch.Tensor:
    """NT-Xent of SimCLR (Chen et al. 2020) for N positive pairs (a[t], b[t]), shapes (N, R).

    Each of the 2N representations is an anchor; its positive is its pair, its negatives are the
    other 2N - 2; the denominator is D of Eq. 3.2 (every other representation, positive included)
    over cosine similarities divided by the temperature. Returns the mean of the 2N terms
    -log(exp(sim(i, pos) / tau) / D(i)). Eq. 3.1 as printed puts both anchors' denominators under
    one numerator; we follow SimCLR's definition, which it cites.
    """
    n = a.shape[0]
    z = F.normalize(torch.cat([a, b]), dim=-1)
    logits = (z @ z.T) / temperature
    logits = logits.masked_fill(torch.eye(2 * n, dtype=torch.bool, device=z.device), float("-inf"))
    positives = torch.cat([torch.arange(n, 2 * n), torch.arange(n)]).to(z.device)
    return F.cross_entropy(logits, positives)


class LabelHead:
    """Label encoding, output size, loss and decoding for one `TaskSpec` (see the module doc)."""

    def __init__(self, spec: TaskSpec, scale: float = 1.0) -> None:
        if spec.label_kind == "quaternion" and spec.label_dim != 4:
            raise ValueError(f"quaternion labels have 4 components, got {spec.label_dim}")
        if spec.label_kind not in ("vector", "angle", "quaternion", "binary"):
            raise ValueError(f"unknown label kind {spec.label_kind!r}")
        if scale <= 0:
            raise ValueError(f"the label scale must be positive, got {scale}")
        self.kind = spec.label_kind
        self.dim = spec.label_dim
        self.scale = scale
        self.angle_unit = 2 * math.pi / (spec.label_period or 2 * math.pi)  # radians per label unit

    @property
    def in_dim(self) -> int:
        """Size of the label encoding fed to a network."""
        return {"angle": 2 * self.dim, "quaternion": 10}.get(self.kind, self.dim)

    @property
    def out_dim(self) -> int:
        """Number of raw network outputs per sample."""
        return 2 * self.dim if self.kind == "angle" else self.dim

    def inputs(self, y: torch.Tensor) -> torch.Tensor:
        """(..., D) labels -> (..., in_dim) network inputs.

        Angles enter as (cos, sin), so 0 and the period are one input. Quaternions enter as the
        10 distinct entries of q q^T, which is continuous and the same for q and -q (a sign
        convention such as w >= 0 would jump where w crosses 0).
        """
        if self.kind == "angle":
            theta = y * self.angle_unit
            return torch.cat([torch.cos(theta), torch.sin(theta)], dim=-1)
        if self.kind == "quaternion":
            rows, cols = torch.triu_indices(4, 4, device=y.device)
            return (y[..., :, None] * y[..., None, :])[..., rows, cols]
        if self.kind == "vector":
            return y / self.scale
        return y

    @float32
    def loss(self, out: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        """Mean training loss of raw outputs (..., out_dim) against labels (..., D)."""
        if self.kind == "angle":
            return cos_sin_loss(out.unflatten(-1, (self.dim, 2)), y * self.angle_unit).mean()
        if self.kind == "quaternion":
            return quaternion_loss(out, y).mean()
        if self.kind == "binary":
            return F.binary_cross_entropy_with_logits(out, y.to(out.dtype))
        return F.mse_loss(out, y / self.scale)

    @float32
    def labels(self, out: torch.Tensor) -> torch.Tensor:
        """Raw outputs (..., out_dim) -> predictions (..., D) in the labels' units."""
        if self.kind == "angle":
            cos, sin = out.unflatten(-1, (self.dim, 2)).unbind(-1)
            theta = torch.remainder(torch.atan2(sin, cos), 2 * math.pi)
            theta = torch.where(theta >= 2 * math.pi, torch.zeros_like(theta), theta)  # float rounding
            return theta / self.angle_unit
        if self.kind == "quaternion":
            return out / out.norm(dim=-1, keepdim=True).clamp_min(_EPS)
        if self.kind == "binary":
            return torch.sigmoid(out)
        return out * self.scale
