"""``iodine`` (Greff et al., 2019) with the thesis' slot initialisations (chapter 6), CPU-sized.

Each slot is a Gaussian posterior q(z) = N(mu, diag exp(logvar)) over an L-d latent. An iteration
samples z, decodes every slot (spatial broadcast) into RGB means and a mask logit, and scores the
image under the pixel-wise mixture sum_k m_k N(x; mu_k, pixel_sigma^2) (masks a softmax over the
slots): the loss is the negative ELBO, -log p(x | z) + KL(q || N(0, I)), per pixel. A refinement
network then updates the posterior parameters lambda = (mu, logvar) from auxiliary inputs (the
image, the slot's means, mask, mask logits and posterior mask, the gradients of the loss with
respect to its means and mask, layer-normed, and the coordinates; beside lambda and its gradient)
through a CNN, an MLP and an LSTM. Training sums the iterations' losses weighted t / T (T = 5);
Adam 3e-4 with warm-up and decay.

The initial lambda is IODINE's own learnt lambda_0 (``init=random``) or a clustering init mapping
centres of a CNN encoder's features to lambda (``kmeans``, ``kmeans-shared``, ``pw``,
``meanshift``); the direct inits have no map to two Gaussian parameters and are usage errors
(thesis Sec. 6.4.3).

CPU-sized (paper in brackets): L = 16 (64), 32-channel CNNs (64), LSTM of 64 (256), batches of 8
images (32 per GPU on 4 GPUs); the auxiliary inputs leave out the likelihood and leave-one-out
likelihood maps, and the gradients are stopped (not differentiated through, as in the paper).
"""

from __future__ import annotations

from typing import Any

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from baselines.api import float32
from baselines.hyperparameters import AT_LEAST_ONE, POSITIVE, Rule
from baselines.slots.inits import DIRECT, INITS
from baselines.slots.method import COMMON_DEFAULTS, COMMON_RULES, Output, SlotMethod
from baselines.slots.networks import BroadcastDecoder, Encoder, grid

IODINE_INITS = tuple(i for i in INITS if i not in DIRECT)
AUX_CHANNELS = 3 + 3 + 1 + 1 + 1 + 3 + 1 + 4  # image, means, mask, logits, posterior, 2 gradients, grid


@float32
def negative_elbo(
    images: Tensor, decoded: Tensor, valid: Tensor, mu: Tensor, logvar: Tensor, pixel_sigma: float
) -> tuple[Tensor, Tensor, Tensor]:
    """(loss per image (B,), mask logits (B, S, H, W), pixel posterior over slots (B, S, H, W)):
    -log p(x | z) + KL, per pixel."""
    means, logits = decoded[:, :, :3], decoded[:, :, 3].masked_fill(~valid[..., None, None], float("-inf"))
    log_masks = torch.log_softmax(logits, 1)
    log_lik = (-0.5 * ((images[:, None] - means) / pixel_sigma) ** 2).sum(
        2
    )  # (B, S, H, W), constants left out
    joint = log_masks + log_lik
    pixels = images.shape[-2] * images.shape[-1]
    nll = -torch.logsumexp(joint, 1).flatten(1).sum(1)
    kl = (0.5 * (mu**2 + logvar.exp() - 1 - logvar)).sum(-1) * valid
    return (nll + kl.sum(1)) / pixels, logits, torch.softmax(joint, 1)


class Refinement(nn.Module):
    """(B*S, AUX_CHANNELS, H, W) auxiliary maps, (B*S, 4L) lambda and its gradient -> (B*S, 2L) update."""

    def __init__(self, latent: int, width: int, hidden: int) -> None:
        super().__init__()
        self.cnn = nn.Sequential(
            nn.Conv2d(AUX_CHANNELS, width, 3, stride=2, padding=1),
            nn.ELU(),
            nn.Conv2d(width, width, 3, stride=2, padding=1),
            nn.ELU(),
            nn.Conv2d(width, width, 3, stride=2, padding=1),
            nn.ELU(),
            nn.AdaptiveAvgPool2d(1),
            nn.Flatten(),
        )
        self.mlp = nn.Sequential(nn.Linear(width, hidden), nn.ELU())
        self.lstm = nn.LSTMCell(hidden + 4 * latent, hidden)
        self.out = nn.Linear(hidden, 2 * latent)

    def forward(
        self, maps: Tensor, vectors: Tensor, state: tuple[Tensor, Tensor] | None
    ) -> tuple[Tensor, tuple[Tensor, Tensor]]:
        h, c = self.lstm(torch.cat([self.mlp(self.cnn(maps)), vectors], -1), state)
        return self.out(h), (h, c)


class IodineNet(nn.Module):
    def __init__(
        self, init: nn.Module, encoder: nn.Module | None, latent: int, width: int, hidden: int,
        decoder: str = "upsample",
    ) -> None:
        super().__init__()
        self.encoder = encoder
        self.init = init
        self.decoder = BroadcastDecoder(latent, width, kind=decoder)
        self.refine = Refinement(latent, width, hidden)


def _normalised(x: Tensor) -> Tensor:
    """Layer norm of each slot's map (no learnt scale), as IODINE normalises its gradient inputs."""
    return F.layer_norm(x, x.shape[-3:])


class Iodine(SlotMethod):
    name = "iodine"
    version = "0.1.0"
    host_samples = False
    defaults: dict[str, Any] = {
        **COMMON_DEFAULTS,
        "latent": 16,
        "dim": 32,
        "iterations": 5,
        "pixel_sigma": 0.1,
        "lr": 3e-4,
    }
    rules = {
        **COMMON_RULES,
        "latent": AT_LEAST_ONE,
        "dim": Rule(2),
        "iterations": AT_LEAST_ONE,
        "pixel_sigma": POSITIVE,
        "lr": POSITIVE,
        "init": Rule(
            choices=IODINE_INITS,
            note="a direct init gives slots, and IODINE needs two "
            "Gaussian parameters per slot: no map, no IODINE (thesis Sec. 6.4.3)",
        ),
    }

    def build(self) -> nn.Module:
        hp = self.hparams
        if hp["init"] in DIRECT:  # the rule refuses it first; a direct caller gets the same reason
            raise ValueError(f"iodine cannot take init={hp['init']}: {self.rules['init'].note}")
        encoder = None if hp["init"] == "random" else Encoder(hp["width"], hp["dim"])
        init = self.make_init(hp["dim"], 2 * hp["latent"])
        return IodineNet(init, encoder, hp["latent"], hp["width"], hp["hidden"], hp["decoder"])

    def forward(self, images: Tensor, slots: int | None, iterations: int | None) -> Output:
        net, hp = self.net, self.hparams
        steps = iterations or hp["iterations"]
        with self.autocast():
            features = (
                net.encoder(images * 2 - 1) if net.encoder is not None else images.flatten(2).transpose(1, 2)
            )
            lam, valid = net.init(features, slots)
        lam = lam.float()
        b, s, _ = lam.shape
        latent = hp["latent"]
        coords = grid(*images.shape[-2:], images.device).permute(2, 0, 1).expand(b, s, -1, -1, -1)
        state, total = None, images.new_zeros(())
        if not torch.is_grad_enabled():
            # Test time: a fresh leaf to take gradients at (a random init's lambda made under no_grad is
            # a view of its parameters, whose graph leads to them and not to it).
            lam = lam.detach().clone()
        with torch.enable_grad():  # the refinement's inputs are gradients, at test time too
            for t in range(steps):
                if not lam.requires_grad:
                    lam = lam.requires_grad_()
                mu, logvar = lam[..., :latent], lam[..., latent:].clamp(-10, 10)
                z = mu + (0.5 * logvar).exp() * torch.randn_like(mu)
                with self.autocast():
                    decoded = net.decoder(z, images.shape[-2:])
                decoded = decoded.float()
                if not decoded.requires_grad:
                    decoded.requires_grad_()
                loss, logits, posterior = negative_elbo(images, decoded, valid, mu, logvar, hp["pixel_sigma"])
                loss = loss.mean()
                total = total + (t + 1) / steps * loss
                if t == steps - 1:
                    break
                grad_lam, grad_dec = torch.autograd.grad(loss, (lam, decoded), retain_graph=True)
                masks = torch.softmax(logits, 1)
                maps = torch.cat(
                    [
                        images[:, None].expand(-1, s, -1, -1, -1),
                        decoded[:, :, :3],
                        masks[:, :, None],
                        logits.nan_to_num(neginf=-20.0)[:, :, None],
                        posterior[:, :, None],
                        _normalised(grad_dec[:, :, :3]),
                        _normalised(grad_dec[:, :, 3:]),
                        coords,
                    ],
                    2,
                ).detach()
                vectors = torch.cat([lam, F.layer_norm(grad_lam, grad_lam.shape[-1:])], -1).detach()
                with self.autocast():
                    delta, state = net.refine(maps.flatten(0, 1), vectors.flatten(0, 1), state)
                lam = lam + delta.float().reshape(b, s, -1) * valid[..., None]
        masks = torch.softmax(logits, 1)
        reconstruction = (
            masks[:, :, None] * decoded[:, :, :3].masked_fill(~valid[..., None, None, None], 0)
        ).sum(1)
        if not torch.is_grad_enabled():
            total, reconstruction, masks = total.detach(), reconstruction.detach(), masks.detach()
        return Output(total / sum((t + 1) / steps for t in range(steps)), reconstruction, masks, valid)
