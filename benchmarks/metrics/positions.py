"""Image-position errors (the thesis' Distractor task: predict the queried object's position)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def pixel_error(p: ArrayLike, p_true: ArrayLike) -> float | NDArray[np.float64]:
    """Euclidean pixel error ||p - p*||, in pixels, per sample.

    ``p`` and ``p_true`` are image positions (..., 2) in pixels, in the same (x, y) or (row, col)
    order; the distance does not depend on which. Returns a float for one position, otherwise an
    array with the batch shape.
    """
    p = np.asarray(p, dtype=np.float64)
    p_true = np.asarray(p_true, dtype=np.float64)
    if p.shape[-1:] != (2,) or p_true.shape[-1:] != (2,):
        raise ValueError(f"positions must have shape (..., 2), got {p.shape} and {p_true.shape}")
    err = np.linalg.norm(p - p_true, axis=-1)
    return float(err) if err.ndim == 0 else err
