"""The modules of Fig. 4.3 in one `nn.Module`: extractor, CNP encoder, segmentation and keypoint
decoders. With no keypoint decoder named (``decoder=None``) it is the context-free baseline: no
encoder, the segmentation decoder sees the point feature alone, offsets come from `DirectOffsets`."""

from __future__ import annotations

import torch
from torch import nn

from baselines.gaml.decoders import DirectOffsets, GraphOffsets, MLPOffsets, SegDecoder
from baselines.gaml.extractor import RGBDExtractor
from baselines.gaml.meta import ContextEncoder, segmentation_latent

DECODERS = ("gaml", "vanilla-ml")


def _he_init(module: nn.Module) -> None:
    """He initialisation (He et al., 2015) with zero biases. PyTorch's default (uniform, a = sqrt(5))
    shrinks the signal's variance about sixfold per ReLU layer; through the extractor's nine layers
    the per-point part of the features all but vanished at initialisation (they varied across the
    points of an image 100x less than their mean), and the decoders learnt slowly from it."""
    if isinstance(module, nn.Linear | nn.Conv2d):
        nn.init.kaiming_normal_(module.weight, nonlinearity="relu")
        if module.bias is not None:
            nn.init.zeros_(module.bias)


class PoseNetwork(nn.Module):
    def __init__(self, decoder: str | None, neighbours: int = 8, hidden: int = 128, feature_dim: int = 64,
                 width: int = 16, point_width: int = 64, length_scale: float = 0.1) -> None:
        super().__init__()
        if decoder is not None and decoder not in DECODERS:
            raise ValueError(f"unknown decoder {decoder!r} (choose from: {', '.join(DECODERS)})")
        self.extractor = RGBDExtractor(feature_dim, width, point_width, length_scale)
        self.encoder = ContextEncoder(feature_dim, hidden, length_scale) if decoder else None
        z_dim = hidden if decoder else 0
        self.seg = SegDecoder(feature_dim, z_dim, hidden)
        self.keypoints: nn.Module
        if decoder == "gaml":
            self.keypoints = GraphOffsets(feature_dim, z_dim, hidden, neighbours, length_scale)
        elif decoder == "vanilla-ml":
            self.keypoints = MLPOffsets(feature_dim, z_dim, hidden, length_scale)
        else:
            self.keypoints = DirectOffsets(feature_dim, hidden, length_scale)
        self.apply(_he_init)
        for decoder_module in (self.seg, self.keypoints):  # start from logit 0 and offsets 0
            nn.init.zeros_([m for m in decoder_module.modules() if isinstance(m, nn.Linear)][-1].weight)

    def features(self, rgb: torch.Tensor, points: torch.Tensor, pixels: torch.Tensor) -> torch.Tensor:
        """(B, N, 3, H, W), (B, N, M, 3), (B, N, M) -> per-point features (B, N, M, F)."""
        return self.extractor.sets(rgb, points, pixels)

    def latent(self, features: torch.Tensor, offsets: torch.Tensor, seg: torch.Tensor) -> torch.Tensor | None:
        """z_kp (B, 9, Z) of the context (Eq. 4.1-4.2); None without an encoder."""
        return None if self.encoder is None else self.encoder(features, offsets, seg)

    def segment(self, features: torch.Tensor, z_kp: torch.Tensor | None) -> torch.Tensor:
        """Logits (B, N, M) that each point lies on the queried object (Eq. 4.4)."""
        return self.seg(features, None if z_kp is None else segmentation_latent(z_kp))

    def offsets(self, features: torch.Tensor, select: torch.Tensor, z_kp: torch.Tensor | None,
                keypoints: torch.Tensor) -> torch.Tensor:
        """Offsets (R, 9, 3) of the R points where ``select`` (B, N, M) holds, in its order (Eq. 4.5/4.7)."""
        b = select.shape[0]
        task = torch.arange(b, device=select.device).view(b, 1, 1).expand(select.shape)[select]
        return self.keypoints(features[select], task, z_kp, keypoints)
