"""Rotations and quaternions: the hand-written bytes the datasets hold, and scipy as a reference."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from generators.rotations import as_xyzw, from_xyzw, quaternion, random_rotation, rot_z


def test_rot_z_is_the_hand_written_matrix_bit_for_bit_and_scipys_to_rounding():
    for angle in np.random.default_rng(0).uniform(-10, 10, 200):
        c, s = np.cos(angle), np.sin(angle)
        assert rot_z(angle).tobytes() == np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]).tobytes()
        np.testing.assert_allclose(rot_z(angle), Rotation.from_rotvec([0, 0, angle]).as_matrix(), atol=1e-15)


def test_quaternion_is_scipys_scalar_first_with_w_non_negative():
    rng = np.random.default_rng(1)
    # random rotations, and half turns (w = 0), where the largest-candidate branch matters
    matrices = [random_rotation(rng) for _ in range(100)]
    matrices += [Rotation.from_rotvec(np.pi * np.eye(3)[k]).as_matrix() for k in range(3)]
    for R in matrices:
        q = quaternion(R)
        ref = Rotation.from_matrix(R).as_quat()[[3, 0, 1, 2]]
        assert q[0] >= 0 and np.linalg.norm(q) == pytest.approx(1.0)
        assert np.allclose(q, ref, atol=1e-12) or np.allclose(q, -ref, atol=1e-12)


def test_xyzw_round_trip_and_random_rotations_are_rotations():
    rng = np.random.default_rng(2)
    for _ in range(20):
        R = random_rotation(rng)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(from_xyzw(as_xyzw(R)), R, atol=1e-12)
    # uniform on SO(3): the rotation angle's mean is pi/2 + 2/pi
    angles = [np.linalg.norm(Rotation.from_matrix(random_rotation(rng)).as_rotvec()) for _ in range(4000)]
    assert np.mean(angles) == pytest.approx(np.pi / 2 + 2 / np.pi, abs=0.03)
