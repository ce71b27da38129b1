"""The networks both slot hosts share: a CNN encoder with a soft positional embedding (per-pixel
features), a spatial broadcast decoder (per-slot RGB and alpha logits), and the small MLP.

As Slot Attention's CLEVR/Multi-dSprites models (Locatello et al., 2020), CPU-sized: ``width``
channels (paper 64) and 3x3 kernels (paper 5x5): four convolutions at full resolution, and a
decoder that broadcasts each slot onto an (H/8, W/8) grid and upsamples it with three stride-2
transposed convolutions, then one convolution to RGB and alpha (the paper's CLEVR decoder
broadcasts to 8x8 and upsamples four times for 128 px; its Multi-dSprites one broadcasts at full
resolution).

Weights start as in the reference implementation (TensorFlow/Keras defaults: Glorot-uniform kernels,
zero biases; `glorot_`), not torch's defaults: those shrink the signal about 2.5x per ReLU layer, so
that after four convolutions the image's colour was about 1/20 of the positional embedding added to
it, and Slot Attention sat for hundreds of steps at the reconstruction of a per-image grey
(scripts/slots_learnability.py; leaderboard/chapter6.md).
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

UPSAMPLINGS = 3  # the decoder's stride-2 layers: images must be a multiple of 8 pixels
KERNEL = 3


def glorot_(module: nn.Module) -> nn.Module:
    """Glorot-uniform weights and zero biases for every linear and (transposed) convolution layer of
    ``module`` (Keras' defaults, which the reference Slot Attention uses); returns ``module``."""
    for layer in module.modules():
        if isinstance(layer, (nn.Linear, nn.Conv2d, nn.ConvTranspose2d)):
            nn.init.xavier_uniform_(layer.weight)
            if layer.bias is not None:
                nn.init.zeros_(layer.bias)
    return module


def mlp(inputs: int, hidden: int, outputs: int) -> nn.Sequential:
    return glorot_(nn.Sequential(nn.Linear(inputs, hidden), nn.ReLU(), nn.Linear(hidden, outputs)))


def grid(h: int, w: int, device: torch.device | str = "cpu") -> Tensor:
    """(h, w, 4): pixel centres' (y, x) in [0, 1] and 1 minus each (Slot Attention's position grid)."""
    ys = (torch.arange(h, device=device, dtype=torch.float32) + 0.5) / h
    xs = (torch.arange(w, device=device, dtype=torch.float32) + 0.5) / w
    yy, xx = torch.meshgrid(ys, xs, indexing="ij")
    return torch.stack([yy, xx, 1 - yy, 1 - xx], -1)


class SoftPosition(nn.Module):
    """Adds a learnt linear map of the position grid to (B, C, H, W) features."""

    def __init__(self, channels: int) -> None:
        super().__init__()
        self.proj = glorot_(nn.Linear(4, channels))

    def forward(self, x: Tensor) -> Tensor:
        # contiguous NCHW: the permuted grid would make the sum channels-last, and torch's CPU
        # (transposed) convolutions are orders of magnitude slower on that layout
        return (x + self.proj(grid(*x.shape[-2:], x.device)).permute(2, 0, 1)).contiguous()


class Encoder(nn.Module):
    """(B, 3, H, W) images -> (B, H*W, dim) per-pixel features (layer-normed, then an MLP)."""

    def __init__(self, width: int, dim: int) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        for i in range(4):
            layers += [nn.Conv2d(3 if i == 0 else width, width, KERNEL, padding=KERNEL // 2), nn.ReLU()]
        self.cnn = glorot_(nn.Sequential(*layers))
        self.position = SoftPosition(width)
        self.norm = nn.LayerNorm(width)
        self.head = mlp(width, width, dim)

    def forward(self, images: Tensor) -> Tensor:
        x = self.position(self.cnn(images)).flatten(2).transpose(1, 2)  # (B, N, width)
        return self.head(self.norm(x))


DECODERS = ("upsample", "broadcast")


def upsamplings(decoder: str) -> int:
    """The stride-2 layers of ``decoder``: its grid is the image's size over 2 to that power."""
    return UPSAMPLINGS if decoder == "upsample" else 0


class BroadcastDecoder(nn.Module):
    """(B, S, dim) slots -> (B, S, channels, H, W): each slot decoded on its own. ``upsample``
    (the paper's CLEVR decoder) broadcasts onto an (H/8, W/8) grid and upsamples it with three
    stride-2 transposed convolutions; ``broadcast`` (its Multi-dSprites decoder, Watters et al.'s
    spatial broadcast) broadcasts onto the full (H, W) grid and applies three convolutions there."""

    def __init__(self, dim: int, width: int, channels: int = 4, kind: str = "upsample") -> None:
        super().__init__()
        self.upsamplings = upsamplings(kind)
        self.position = SoftPosition(dim)
        layers: list[nn.Module] = []
        for i in range(UPSAMPLINGS):  # as many hidden layers in either decoder
            into = dim if i == 0 else width
            layer = (nn.ConvTranspose2d(into, width, 4, stride=2, padding=1) if self.upsamplings
                     else nn.Conv2d(into, width, KERNEL, padding=KERNEL // 2))
            layers += [layer, nn.ReLU()]
        layers.append(nn.Conv2d(width, channels, KERNEL, padding=KERNEL // 2))
        self.net = glorot_(nn.Sequential(*layers))

    def forward(self, slots: Tensor, size: tuple[int, int]) -> Tensor:
        b, s, d = slots.shape
        h, w = size[0] >> self.upsamplings, size[1] >> self.upsamplings
        x = slots.reshape(b * s, d, 1, 1).expand(-1, -1, h, w)
        out = self.net(self.position(x))
        return out.reshape(b, s, *out.shape[1:])


def check_size(size: tuple[int, ...], decoder: str = "upsample") -> None:
    """A `ValueError` unless the decoder can make (H, W) images."""
    step = 1 << upsamplings(decoder)
    if size[-1] % step or size[-2] % step:
        raise ValueError(f"slot decoders need images a multiple of {step} pixels, got {size[-2]}x{size[-1]}")


def composite(decoded: Tensor, valid: Tensor) -> tuple[Tensor, Tensor]:
    """(B, S, 4, H, W) RGB and alpha logits, (B, S) valid slots -> (image (B, 3, H, W), masks (B, S, H, W)):
    the alpha-weighted sum, alphas a softmax over the valid slots."""
    logits = decoded[:, :, 3].masked_fill(~valid[..., None, None], float("-inf"))
    masks = torch.softmax(logits, 1)
    rgb = decoded[:, :, :3].masked_fill(~valid[..., None, None, None], 0.0)  # 0 * anything stays 0
    image = (masks[:, :, None] * rgb).sum(1)
    return image, masks
