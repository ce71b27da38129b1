"""Grasping metrics of the thesis' ConDex chapter (Sec. 7.4.1)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

THRESHOLD = 0.5


def _binary(outcomes: ArrayLike, name: str) -> NDArray[np.bool_]:
    values = np.asarray(outcomes).reshape(-1)
    if values.size == 0:
        raise ValueError(f"{name} is empty")
    if not np.isin(values, (0, 1)).all():
        raise ValueError(f"{name} must be binary (0/1 or bool)")
    return values.astype(bool)


def grasp_error_rate(scores: ArrayLike, outcomes: ArrayLike, threshold: float = THRESHOLD) -> float:
    """Grasp error rate (thesis Eq. 7.3): (FP + FN) / (P + N), a fraction in [0, 1].

    A grasp candidate is predicted a success when its quality score Q in [0, 1] is above the
    threshold (strictly: "higher than 50 %"), a failure otherwise; ``outcomes`` are the true binary
    results (1 = success) and P + N is the number of candidates.
    """
    predicted = np.asarray(scores, dtype=np.float64).reshape(-1) > threshold
    truth = _binary(outcomes, "outcomes")
    if predicted.shape != truth.shape:
        raise ValueError(f"{predicted.size} scores for {truth.size} outcomes")
    return float(np.mean(predicted != truth))


def grasp_accuracy(success: ArrayLike) -> float:
    """Grasp accuracy (thesis Eq. 7.4): successful grasp trials / all grasp trials, in [0, 1].

    A trial is a grasp the robot executes (in simulation or on the real robot), successful when
    the object is lifted and dropped at the target. This is not 1 - `grasp_error_rate`, which
    scores a classifier over all candidates: here ``success`` holds one outcome per executed trial.
    """
    return float(np.mean(_binary(success, "success")))
