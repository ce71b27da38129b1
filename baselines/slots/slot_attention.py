"""``slot-attention`` (Locatello et al., 2020) with the thesis' slot initialisations (chapter 6).

The CNN encoder's per-pixel features (with a soft positional embedding) are attended by the slots
for 3 iterations: a softmax over the slots (slots compete for pixels), a weighted mean over the
pixels, a GRU and a residual MLP update. Each slot is decoded by a spatial broadcast decoder into
RGB and an alpha logit; the image is the alpha-weighted sum (alphas a softmax over the slots) and the
loss the MSE against the input. Adam 4e-4 with warm-up and exponential decay. CPU-sized (paper in
brackets): 32-d features and slots (64), 32 CNN channels (64), 64 MLP units (128).
"""

from __future__ import annotations

from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from baselines.api import float32
from baselines.hyperparameters import AT_LEAST_ONE, POSITIVE, Rule
from baselines.slots.inits import INITS
from baselines.slots.method import COMMON_DEFAULTS, COMMON_RULES, Output, SlotMethod
from baselines.slots.networks import BroadcastDecoder, Encoder, composite, mlp

ATTENTION_EPS = 1e-8


@float32
def _attention(k: Tensor, q: Tensor, valid: Tensor) -> Tensor:
    """(B, N, D) keys, (B, S, D) queries -> (B, S, N) weights: softmax over the valid slots, then
    normalised over the pixels (the weighted mean of the updates)."""
    logits = (k @ q.transpose(1, 2)) * k.shape[-1] ** -0.5  # (B, N, S)
    attn = torch.softmax(logits.masked_fill(~valid[:, None], float("-inf")), -1)
    attn = (attn + ATTENTION_EPS) * valid[:, None]
    return (attn / attn.sum(1, keepdim=True).clamp_min(ATTENTION_EPS)).transpose(1, 2)  # invalid: 0


class SlotAttentionModule(nn.Module):
    def __init__(self, dim: int, hidden: int) -> None:
        super().__init__()
        self.norm_inputs, self.norm_slots, self.norm_mlp = (
            nn.LayerNorm(dim),
            nn.LayerNorm(dim),
            nn.LayerNorm(dim),
        )
        self.q, self.k, self.v = (nn.Linear(dim, dim, bias=False) for _ in range(3))
        self.gru = nn.GRUCell(dim, dim)
        self.mlp = mlp(dim, hidden, dim)

    def forward(self, inputs: Tensor, slots: Tensor, valid: Tensor, iterations: int) -> Tensor:
        inputs = self.norm_inputs(inputs)
        k, v = self.k(inputs), self.v(inputs)
        b, s, d = slots.shape
        for _ in range(iterations):
            attn = _attention(k, self.q(self.norm_slots(slots)), valid)
            updates = attn.to(v.dtype) @ v
            slots = self.gru(updates.reshape(b * s, d), slots.reshape(b * s, d)).reshape(b, s, d)
            slots = slots + self.mlp(self.norm_mlp(slots))
        return slots


class SlotAttentionNet(nn.Module):
    def __init__(self, init: nn.Module, width: int, dim: int, hidden: int, decoder: str = "upsample") -> None:
        super().__init__()
        self.encoder = Encoder(width, dim)
        self.init = init
        self.attention = SlotAttentionModule(dim, hidden)
        self.decoder = BroadcastDecoder(dim, width, kind=decoder)


class SlotAttention(SlotMethod):
    name = "slot-attention"
    version = "0.1.0"
    defaults: dict[str, Any] = {**COMMON_DEFAULTS, "dim": 32, "iterations": 3, "lr": 4e-4}
    rules = {
        **COMMON_RULES,
        "init": Rule(choices=INITS),
        "dim": Rule(2),
        "iterations": AT_LEAST_ONE,
        "lr": POSITIVE,
    }

    def build(self) -> nn.Module:
        hp = self.hparams
        init = self.make_init(hp["dim"], hp["dim"])
        return SlotAttentionNet(init, hp["width"], hp["dim"], hp["hidden"], hp["decoder"])

    def forward(self, images: Tensor, slots: int | None, iterations: int | None) -> Output:
        net = self.net
        with self.autocast():
            features = net.encoder(images * 2 - 1)  # (B, N, D)
            z, valid = net.init(features, slots)
            z = net.attention(features, z, valid, iterations or self.hparams["iterations"])
            decoded = net.decoder(z, images.shape[-2:])
        reconstruction, masks = _composite(decoded, valid)
        return Output(F.mse_loss(reconstruction, images), reconstruction, masks, valid)


@float32
def _composite(decoded: Tensor, valid: Tensor) -> tuple[Tensor, Tensor]:
    return composite(decoded, valid)
