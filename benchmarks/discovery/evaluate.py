"""Scoring a discovery method on a split: every image once, in batches, against its label map.

- ``fg_ari`` (the headline; the thesis' "ARI" column is foreground ARI) and ``ari``: the predicted
  masks, upsampled (bilinear) to the stored label map's size, argmax over the slots, against the
  label map (`benchmarks.metrics.clustering`); images without foreground pixels are left out of
  fg-ARI's mean (it is undefined there).
- ``psnr`` and ``ssim``: the reconstruction, clipped to [0, 1], against the image the model saw
  (at its input size). A perfect reconstruction (infinite PSNR) is capped at `PSNR_CAP` dB.
- ``slots``: the mean number of slots per image (mean-shift's vary; the others' is K, or the
  test-time count where the init can take one).

LPIPS is left out: it needs pretrained AlexNet or VGG weights, which cannot be downloaded here, and
an untrained network would not be LPIPS.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

from baselines.api import DiscoveryBatch, Method
from benchmarks.discovery.images import SplitImages
from benchmarks.metrics import METRICS

PSNR_CAP = 100.0
EVAL_BATCH = 16


def predict_labels(
    method: Method, data: SplitImages, device: str, slots: int | None = None, iterations: int | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(label maps (N, H, W) uint8 at the stored size, reconstructions (N, h, w, 3) float32 in [0, 1],
    slot counts (N,)) of every image of ``data``."""
    labels, recons, counts = [], [], []
    size = data.masks.shape[-2:]
    for start in range(0, len(data), EVAL_BATCH):
        rows = np.arange(start, min(start + EVAL_BATCH, len(data)))
        batch = DiscoveryBatch(data.batch(rows), slots, iterations).to(device)
        with torch.no_grad():
            pred = method.predict(batch)
        masks = pred.masks.float()
        if masks.shape[-2:] != size:
            masks = F.interpolate(masks, size=tuple(size), mode="bilinear", align_corners=False)
        labels.append(masks.argmax(1).to(torch.uint8).cpu().numpy())
        recons.append(pred.reconstruction.float().clamp(0, 1).permute(0, 2, 3, 1).cpu().numpy())
        counts.append(METRICS.get("slots")(pred.masks.float().cpu().numpy()))
    return np.concatenate(labels), np.concatenate(recons), np.concatenate(counts)


def score(
    data: SplitImages, labels: np.ndarray, recons: np.ndarray, counts: np.ndarray, metrics: tuple[str, ...]
) -> dict[str, float]:
    """Every metric of ``metrics`` (names in `benchmarks.metrics.METRICS`, or ``slots``), mean over images."""
    images = data.images.transpose(0, 2, 3, 1).astype(np.float32) / 255.0
    values = {
        "fg_ari": lambda: np.nanmean(METRICS.get("fg_ari")(data.masks, labels)),
        "ari": lambda: np.mean(METRICS.get("ari")(data.masks, labels)),
        "psnr": lambda: np.mean(np.minimum(METRICS.get("psnr")(recons, images, data_range=1.0), PSNR_CAP)),
        "ssim": lambda: np.mean(METRICS.get("ssim")(recons, images, data_range=1.0)),
        "slots": lambda: np.mean(counts),
    }
    return {m: float(values[m]()) for m in metrics}


def evaluate(
    method: Method,
    data: SplitImages,
    device: str,
    metrics: tuple[str, ...],
    slots: int | None = None,
    iterations: int | None = None,
) -> tuple[dict[str, float], np.ndarray]:
    """The metrics and the predicted label maps of every image of a split."""
    labels, recons, counts = predict_labels(method, data, device, slots, iterations)
    return score(data, labels, recons, counts, metrics), labels
