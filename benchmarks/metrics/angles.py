"""Angles and rotations: the thesis' azimuth error and losses, quaternions, the angle between rotations.

Angles are in radians unless a name says ``_deg``. Quaternions are scalar-first, ``(w, x, y, z)``;
q and -q are the same rotation. Functions take one sample or a batch along the leading axes and
return a float or an array with the batch shape.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

TAU = 2.0 * np.pi


def _out(value: NDArray[np.float64]) -> float | NDArray[np.float64]:
    return float(value) if value.ndim == 0 else value


def angular_error(y: ArrayLike, y_true: ArrayLike, period: float = TAU) -> float | NDArray[np.float64]:
    """The thesis' prediction error for 1D azimuth (Eq. 3.4-3.5), in the units of ``period``.

    E = min{|y - y*|, |y + P - y*|, |y - P - y*|} with P the period (360 for degrees, 2*pi for
    radians): the distance between coterminal angles, in [0, P/2]. We compute it as the circular
    distance |((y - y* + P/2) mod P) - P/2|, which equals Eq. 3.4 whenever |y - y*| <= 1.5 P
    (always when both lie in one period, e.g. [0, 360)) and stays the circular distance for raw
    regression outputs outside that range, where Eq. 3.4 taken literally would not.
    """
    diff = np.asarray(y, dtype=np.float64) - np.asarray(y_true, dtype=np.float64)
    return _out(np.abs(np.mod(diff + period / 2, period) - period / 2))


def angular_error_deg(y: ArrayLike, y_true: ArrayLike) -> float | NDArray[np.float64]:
    """`angular_error` of azimuths given in radians, reported in degrees (the tables' unit)."""
    return _out(np.degrees(angular_error(y, y_true, TAU)))


def cos_sin_loss(y: ArrayLike, y_true: ArrayLike) -> float | NDArray[np.float64]:
    """The thesis' cosine-sine loss for ShapeNet1D (Eq. 3.3), per sample, angles in radians.

    L = |cos y - cos y*|^2 + |sin y - sin y*|^2, the squared chord between the two angles on the
    unit circle (= 2 - 2 cos(y - y*)), in [0, 4]; dimensionless.
    """
    y = np.asarray(y, dtype=np.float64)
    y_true = np.asarray(y_true, dtype=np.float64)
    return _out((np.cos(y) - np.cos(y_true)) ** 2 + (np.sin(y) - np.sin(y_true)) ** 2)


def quaternion_loss(q: ArrayLike, q_true: ArrayLike) -> float | NDArray[np.float64]:
    """The thesis' sign-invariant quaternion loss for ShapeNet2D (Eq. 3.6), per sample.

    L = min{ ||q* - q/||q|| ||, ||q* + q/||q|| || } (Euclidean norms, not squared) for a predicted
    quaternion q of any non-zero norm and a true unit quaternion q*, shapes (..., 4). Zero when q
    is a positive multiple of q* or of -q*; at most sqrt(2); dimensionless.
    """
    q = np.asarray(q, dtype=np.float64)
    q_true = np.asarray(q_true, dtype=np.float64)
    unit = q / np.linalg.norm(q, axis=-1, keepdims=True)
    minus = np.linalg.norm(q_true - unit, axis=-1)
    plus = np.linalg.norm(q_true + unit, axis=-1)
    return _out(np.minimum(minus, plus))


def quat_to_matrix(q: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices (..., 3, 3) of quaternions (..., 4) in (w, x, y, z) order, normalised first."""
    q = np.asarray(q, dtype=np.float64)
    w, x, y, z = np.moveaxis(q / np.linalg.norm(q, axis=-1, keepdims=True), -1, 0)
    rows = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def matrix_to_quat(R: ArrayLike) -> NDArray[np.float64]:
    """Unit quaternions (..., 4), (w, x, y, z) with w >= 0, of rotation matrices (..., 3, 3).

    Shepperd's method: of the four algebraically equal forms, each sample uses the one divided by
    its largest quaternion component, so no form divides by a number near zero.
    """
    m = np.asarray(R, dtype=np.float64)
    m00, m01, m02 = m[..., 0, 0], m[..., 0, 1], m[..., 0, 2]
    m10, m11, m12 = m[..., 1, 0], m[..., 1, 1], m[..., 1, 2]
    m20, m21, m22 = m[..., 2, 0], m[..., 2, 1], m[..., 2, 2]
    # candidate k is 4 q_k q (proportional to q) and its own k-th entry is 4 q_k^2
    candidates = np.stack([
        np.stack([1 + m00 + m11 + m22, m21 - m12, m02 - m20, m10 - m01], axis=-1),
        np.stack([m21 - m12, 1 + m00 - m11 - m22, m01 + m10, m02 + m20], axis=-1),
        np.stack([m02 - m20, m01 + m10, 1 - m00 + m11 - m22, m12 + m21], axis=-1),
        np.stack([m10 - m01, m02 + m20, m12 + m21, 1 - m00 - m11 + m22], axis=-1),
    ], axis=-2)
    best = np.argmax(np.diagonal(candidates, axis1=-2, axis2=-1), axis=-1)
    q = np.take_along_axis(candidates, best[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def rotation_angle(R_a: ArrayLike, R_b: ArrayLike) -> float | NDArray[np.float64]:
    """Geodesic angle between rotations, radians in [0, pi]: the angle of R_a^T R_b.

    theta = atan2(||vee(M - M^T)|| / 2, (tr M - 1) / 2) with M = R_a^T R_b, equal to
    arccos((tr M - 1) / 2) for rotations but accurate near 0 and pi, and defined (no NaN) for
    slightly non-orthonormal estimates. Shapes (..., 3, 3), broadcast against each other.
    """
    R_a = np.asarray(R_a, dtype=np.float64)
    R_b = np.asarray(R_b, dtype=np.float64)
    M = np.swapaxes(R_a, -1, -2) @ R_b
    skew = np.stack([M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0],
                     M[..., 1, 0] - M[..., 0, 1]], axis=-1)
    cos = (np.trace(M, axis1=-2, axis2=-1) - 1) / 2
    return _out(np.arctan2(np.linalg.norm(skew, axis=-1) / 2, cos))


def quaternion_angle(q_a: ArrayLike, q_b: ArrayLike) -> float | NDArray[np.float64]:
    """Geodesic angle between the rotations of two quaternions (..., 4), radians in [0, pi].

    theta = 4 atan2(||a - s b||, ||a + s b||) for unit a, b and s = sign(a . b), i.e.
    2 arccos(|a . b|) in a form that stays accurate near 0; sign-invariant in either argument.
    """
    a = np.asarray(q_a, dtype=np.float64)
    b = np.asarray(q_b, dtype=np.float64)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    b = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0, -b, b)
    return _out(4 * np.arctan2(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1)))
