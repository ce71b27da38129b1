"""Plain regression errors."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def squared_error(y: ArrayLike, y_true: ArrayLike) -> float | NDArray[np.float64]:
    """Per-sample squared error summed over the label's last axis; its mean over samples is the
    MSE the thesis reports for Pascal1D (a scalar label normalised to [0, 10])."""
    diff = np.asarray(y, np.float64) - np.asarray(y_true, np.float64)
    out = (diff.reshape(diff.shape[:-1] + (-1,)) ** 2).sum(-1) if diff.ndim else diff**2
    return float(out) if np.ndim(out) == 0 else out
