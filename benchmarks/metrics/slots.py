"""Slot counts of object-discovery predictions."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def slot_count(masks: ArrayLike) -> NDArray[np.int64]:
    """(B,) the slots with any mass in each image's (B, S, H, W) soft masks: a model that pads its
    slots (mean-shift finds a number per image) gives the padding all-zero masks."""
    a = np.asarray(masks)
    if a.ndim != 4:
        raise ValueError(f"masks must be (B, S, H, W), got {a.shape}")
    return (a.reshape(*a.shape[:2], -1) > 0).any(-1).sum(-1).astype(np.int64)
