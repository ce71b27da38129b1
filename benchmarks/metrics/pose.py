"""6D pose errors and accuracies, in the manner of bop_toolkit's ``pose_error.py``.

A pose is ``R`` (3, 3) and ``t`` (3,), object-to-camera, metres (DESIGN.md). Every function takes
one pose or a batch: ``R`` (..., 3, 3) and ``t`` (..., 3), with estimated and true poses
broadcast against each other (e.g. N estimates of one true pose). Errors return a float for one
pose and an array with the batch shape otherwise; accuracies return the fraction of poses, in
[0, 1], that pass. Model points ``pts`` (M, 3) are in the object frame, metres.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from benchmarks.metrics.angles import rotation_angle

# Poses x points per chunk of a batched computation: bounds the temporary arrays (and keeps them in cache).
CHUNK_FLOATS = 1 << 17
# Points per KD-tree query in ADD-S: few large queries amortise the thread start-up of workers=-1.
QUERY_POINTS = 1 << 20


def _poses(R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike):
    """Flatten broadcast batches of poses to (N, 3, 3) and (N, 3); also return the batch shape."""
    named = {"R_est": R_est, "t_est": t_est, "R_gt": R_gt, "t_gt": t_gt}
    pairs = []  # (array, the shape of one element)
    for name, value in named.items():
        a = np.asarray(value, dtype=np.float64)
        tail = (3, 3) if name.startswith("R") else (3,)
        if a.shape[a.ndim - len(tail):] != tail:
            raise ValueError(f"{name} must have shape (..., {', '.join(map(str, tail))}), not {a.shape}")
        pairs.append((a, tail))
    shape = np.broadcast_shapes(*(a.shape[: a.ndim - len(tail)] for a, tail in pairs))
    flat = [np.broadcast_to(a, shape + tail).reshape((-1, *tail)) for a, tail in pairs]
    return (*flat, shape)


def _points(pts: ArrayLike) -> NDArray[np.float64]:
    pts = np.asarray(pts, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0:
        raise ValueError(f"pts must have shape (M, 3) with M > 0, got {pts.shape}")
    return pts


def _out(value: NDArray[np.float64], shape: tuple[int, ...]) -> float | NDArray[np.float64]:
    return float(value[0]) if shape == () else value.reshape(shape)


def _transform(A: NDArray[np.float64], b: NDArray[np.float64], pts: NDArray[np.float64]):
    """Yield (start, A_i pts + b_i as (M, n, 3)) over chunks of the N affine maps (A (N,3,3), b (N,3))."""
    step = max(1, QUERY_POINTS // len(pts))
    for start in range(0, len(A), step):
        a, c = A[start:start + step], b[start:start + step]
        # one BLAS product for the whole chunk: column 3n+i of W holds row i of A_n
        W = a.transpose(2, 0, 1).reshape(3, -1)
        yield start, (pts @ W + c.reshape(-1)).reshape(len(pts), len(a), 3)


def _quadratic_features(pts: NDArray[np.float64]) -> NDArray[np.float64]:
    """(M, 10) monomials of each point, so that ||A x + b||^2 = coefficients(A, b) . features(x)."""
    x, y, z = pts.T
    return np.stack([x * x, y * y, z * z, 2 * x * y, 2 * x * z, 2 * y * z, x, y, z, np.ones_like(x)], axis=1)


def _quadratic_coefficients(A: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """(N, 10): the entries of A^T A, 2 A^T b and b^T b matching `_quadratic_features`."""
    G = A.transpose(0, 2, 1) @ A
    Atb = np.einsum("nji,nj->ni", A, b)
    return np.stack([G[:, 0, 0], G[:, 1, 1], G[:, 2, 2], G[:, 0, 1], G[:, 0, 2], G[:, 1, 2],
                     2 * Atb[:, 0], 2 * Atb[:, 1], 2 * Atb[:, 2], np.einsum("ni,ni->n", b, b)], axis=1)


def add(R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike,
        pts: ArrayLike) -> float | NDArray[np.float64]:
    """ADD (Hinterstoisser et al., 2013; thesis Eq. 4.10), metres.

    ADD = (1/m) sum_x ||(R x + t) - (R* x + t*)||: the mean distance between each model point
    under the estimated pose and the same point under the true pose.

    With A = R - R* and b = t - t* each squared distance is x^T A^T A x + 2 b^T A x + b^T b, so one
    (N, 10) x (10, M) matrix product gives all N x M of them without forming the transformed
    points (``mvbench perf --case metrics`` compares it with a per-pose loop). The expansion's
    rounding stays below 1e-8 m for objects and offsets under a metre.
    """
    R_est, t_est, R_gt, t_gt, shape = _poses(R_est, t_est, R_gt, t_gt)
    features = _quadratic_features(_points(pts)).T
    coefficients = _quadratic_coefficients(R_est - R_gt, t_est - t_gt)
    out = np.empty(len(coefficients))
    step = max(1, CHUNK_FLOATS // features.shape[1])
    for start in range(0, len(coefficients), step):
        squared = coefficients[start:start + step] @ features
        np.sqrt(np.maximum(squared, 0.0, out=squared), out=squared)  # rounding can dip below 0
        out[start:start + step] = squared.mean(axis=1)
    return _out(out, shape)


def add_s(R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike,
          pts: ArrayLike) -> float | NDArray[np.float64]:
    """ADD-S, the symmetric average distance (Hinterstoisser et al., 2013; thesis Eq. 4.11), metres.

    ADD-S = (1/m) sum_{x1} min_{x2} ||(R x1 + t) - (R* x2 + t*)||: for each model point under the
    estimated pose, the distance to the closest model point under the true pose, averaged. (BOP
    averages the other way, over the true points; the two agree when the estimate maps the point
    set onto itself.) Because R* is a rotation the distance equals ||R*^T (R x1 + t - t*) - x2||,
    so one KD-tree over the model points answers every pose in the batch.
    """
    from scipy.spatial import cKDTree

    R_est, t_est, R_gt, t_gt, shape = _poses(R_est, t_est, R_gt, t_gt)
    pts = _points(pts)
    R_gt_T = R_gt.transpose(0, 2, 1)
    tree = cKDTree(pts)
    out = np.empty(len(R_est))
    for start, moved in _transform(R_gt_T @ R_est, (R_gt_T @ (t_est - t_gt)[..., None])[..., 0], pts):
        dist, _ = tree.query(moved.reshape(-1, 3), k=1, workers=-1)
        out[start:start + moved.shape[1]] = dist.reshape(len(pts), -1).mean(axis=0)
    return _out(out, shape)


def add_or_adds(R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike, pts: ArrayLike,
                symmetric: bool) -> float | NDArray[np.float64]:
    """ADD(-S), metres: ADD-S for an object tagged symmetric, ADD otherwise (thesis Sec. 4.5)."""
    return (add_s if symmetric else add)(R_est, t_est, R_gt, t_gt, pts)


def add_accuracy(errors: ArrayLike, diameter: ArrayLike, fraction: float = 0.1) -> float:
    """ADD-kd accuracy: the fraction of poses whose ADD(-S) error is below ``fraction`` x diameter.

    ``errors`` (N,) from `add`, `add_s` or `add_or_adds`, metres; ``diameter`` in metres, one value
    or one per pose (so poses of several objects can be scored together). The thesis reports
    ADD-0.1d and ADD-0.3d (Sec. 4.5.2, 5.5.1); "below" is strict.
    """
    errors = np.asarray(errors, dtype=np.float64)
    return float(np.mean(errors < fraction * np.asarray(diameter, dtype=np.float64)))


def add_s_acc_01(errors: ArrayLike, diameter: ArrayLike) -> float:
    """`add_accuracy` at 10 % of the diameter: ADD-0.1d, ADD-S-0.1d or ADD(-S)-0.1d, as the errors
    fed are from `add`, `add_s` or `add_or_adds`."""
    return add_accuracy(errors, diameter, 0.1)


def add_s_acc_03(errors: ArrayLike, diameter: ArrayLike) -> float:
    """`add_accuracy` at 30 % of the diameter: ADD-0.3d, ADD-S-0.3d or ADD(-S)-0.3d, as the errors
    fed are from `add`, `add_s` or `add_or_adds`."""
    return add_accuracy(errors, diameter, 0.3)


def rotation_error(R_est: ArrayLike, R_gt: ArrayLike) -> float | NDArray[np.float64]:
    """Rotation error, radians in [0, pi]: the geodesic angle of R_est^T R_gt (`angles.rotation_angle`)."""
    return rotation_angle(R_est, R_gt)


def rotation_error_deg(R_est: ArrayLike, R_gt: ArrayLike) -> float | NDArray[np.float64]:
    """`rotation_error` in degrees, the tables' unit."""
    err = np.degrees(rotation_angle(R_est, R_gt))
    return float(err) if np.ndim(err) == 0 else err


def translation_error(t_est: ArrayLike, t_gt: ArrayLike) -> float | NDArray[np.float64]:
    """Translation error ||t - t*||, metres; shapes (..., 3), broadcast."""
    err = np.linalg.norm(np.asarray(t_est, dtype=np.float64) - np.asarray(t_gt, dtype=np.float64), axis=-1)
    return float(err) if err.ndim == 0 else err


def n_deg_m_cm_accuracy(R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike,
                        degrees: float, cm: float) -> float:
    """n° m cm accuracy: the fraction of poses with rotation error < n degrees and translation
    error < m centimetres, both strict (thesis Sec. 5.5.1, as in RePoNet and NOCS)."""
    R_est, t_est, R_gt, t_gt, _ = _poses(R_est, t_est, R_gt, t_gt)
    ok = (np.degrees(rotation_angle(R_est, R_gt)) < degrees) & (translation_error(t_est, t_gt) < cm / 100)
    return float(np.mean(ok))


def accuracy_5deg_2cm(R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike) -> float:
    """5°2cm accuracy (`n_deg_m_cm_accuracy`)."""
    return n_deg_m_cm_accuracy(R_est, t_est, R_gt, t_gt, 5.0, 2.0)


def accuracy_5deg_5cm(R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike) -> float:
    """5°5cm accuracy (`n_deg_m_cm_accuracy`)."""
    return n_deg_m_cm_accuracy(R_est, t_est, R_gt, t_gt, 5.0, 5.0)


def accuracy_10deg_5cm(R_est: ArrayLike, t_est: ArrayLike, R_gt: ArrayLike, t_gt: ArrayLike) -> float:
    """10°5cm accuracy (`n_deg_m_cm_accuracy`)."""
    return n_deg_m_cm_accuracy(R_est, t_est, R_gt, t_gt, 10.0, 5.0)


def keypoint_offset_l1(pred: ArrayLike, true: ArrayLike) -> NDArray[np.float64]:
    """The keypoint-offset L1 error of each point (the thesis' "L1 Loss", metres): predicted against
    true offsets (..., 9, 3) from the point to each keypoint, summed over xyz, averaged over the
    keypoints."""
    diff = np.asarray(pred, dtype=np.float64) - np.asarray(true, dtype=np.float64)
    return np.abs(diff).sum(-1).mean(-1)
