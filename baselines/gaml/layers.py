"""The fully connected building blocks of the encoder and decoders (Table 4.7)."""

from __future__ import annotations

import torch
from torch import nn


def mlp(sizes: list[int], out_relu: bool = False) -> nn.Sequential:
    """Linear layers with ReLU between them, and after the last one if ``out_relu`` (Sec. 4.5.4:
    ReLU after every FC layer except the outputs of the segmentation and global GNN decoders)."""
    layers: list[nn.Module] = []
    for i, (n_in, n_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        layers.append(nn.Linear(n_in, n_out))
        if out_relu or i < len(sizes) - 2:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class JoinedLinear(nn.Module):
    """A linear layer on a concatenation (a ⊕ b ⊕ ...), computed part by part.

    W (a ⊕ b) = W_a a + W_b b, so a part shared by many rows (a task's latent z, a keypoint's
    embedding) is projected once and broadcast, instead of being copied into every row first. The
    caller shapes the parts so that they broadcast; one bias.
    """

    def __init__(self, in_dims: list[int], out_dim: int) -> None:
        super().__init__()
        self.parts = nn.ModuleList(nn.Linear(d, out_dim, bias=i == 0) for i, d in enumerate(in_dims))

    def project(self, i: int, x: torch.Tensor) -> torch.Tensor:
        """Part i alone (the bias belongs to part 0)."""
        return self.parts[i](x)

    def forward(self, *xs: torch.Tensor) -> torch.Tensor:
        out = self.parts[0](xs[0])
        for part, x in zip(self.parts[1:], xs[1:], strict=True):
            out = out + part(x)
        return out
