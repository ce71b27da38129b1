"""Latency: the mean wall-clock seconds per query image (the few-shot pose kind reports it in all
and per stage: segmentation, adaptation, registration, refinement)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def mean_seconds(seconds: ArrayLike) -> float:
    """The mean of per-query timings, seconds."""
    return float(np.mean(np.asarray(seconds, np.float64)))
