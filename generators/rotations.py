"""Rotations and quaternions, in one place.

- `rot_z`: the turn about the z axis (world up) that recipes, rooms and grippers use.
- `quaternion`: the unit quaternion (w, x, y, z) of a matrix, w >= 0 (the regression labels).
- `as_xyzw` / `from_xyzw`: the (x, y, z, w) order of pybullet and scipy.
- `random_rotation`: uniform on SO(3).

`rot_z` builds ``[[c, -s, 0], [s, c, 0], [0, 0, 1]]`` from ``np.cos`` and ``np.sin`` itself
rather than through scipy, whose matrices may differ in the last bit: stored datasets hold these
bytes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def rot_z(angle: float) -> np.ndarray:
    """3x3 rotation by ``angle`` radians about z, counter-clockwise seen from +z."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def quaternion(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix, with w >= 0 (q and -q are the same)."""
    m = np.asarray(R, float)
    # The largest of the four candidates keeps the division well conditioned (Shepperd's method).
    trace = np.trace(m)
    k = int(np.argmax([trace, m[0, 0], m[1, 1], m[2, 2]]))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    else:
        i, j, n = (k - 1, k % 3, (k + 1) % 3)
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[n, n])
        q = np.empty(4)
        q[0] = (m[n, j] - m[j, n]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + n] = (m[n, i] + m[i, n]) / s
    q = np.asarray(q, float)
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def as_xyzw(R: np.ndarray) -> list[float]:
    """(x, y, z, w) of a rotation matrix, as pybullet takes it."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_quat().tolist()


def from_xyzw(quat: Sequence[float]) -> np.ndarray:
    """The rotation matrix of an (x, y, z, w) quaternion, as pybullet returns it."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_quat(quat).as_matrix()


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A rotation uniform on SO(3) (Shoemake's quaternion method)."""
    u1, u2, u3 = rng.random(3)
    q = np.array(
        [
            np.sqrt(1 - u1) * np.sin(2 * np.pi * u2),
            np.sqrt(1 - u1) * np.cos(2 * np.pi * u2),
            np.sqrt(u1) * np.sin(2 * np.pi * u3),
            np.sqrt(u1) * np.cos(2 * np.pi * u3),
        ]
    )
    return from_xyzw(q)
