import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from benchmarks.metrics import angles


def _eq_3_4(y, y_true, period):
    """The thesis' Eq. 3.4-3.5 as written."""
    return np.minimum.reduce([np.abs(y - y_true), np.abs(y + period - y_true), np.abs(y - period - y_true)])


def test_angular_error_wraps_round_the_circle():
    assert angles.angular_error(350, 10, period=360) == pytest.approx(20)
    assert angles.angular_error(10, 350, period=360) == pytest.approx(20)
    assert angles.angular_error(0, 180, period=360) == pytest.approx(180)
    assert angles.angular_error(np.radians(350), np.radians(10)) == pytest.approx(np.radians(20))
    assert angles.angular_error_deg(np.radians(350), np.radians(10)) == pytest.approx(20)


def test_angular_error_equals_the_thesis_formula_within_one_period():
    rng = np.random.default_rng(0)
    y, y_true = rng.uniform(0, 360, 1000), rng.uniform(0, 360, 1000)
    np.testing.assert_allclose(angles.angular_error(y, y_true, 360), _eq_3_4(y, y_true, 360), atol=1e-9)


def test_angular_error_treats_coterminal_predictions_as_equal():
    # Eq. 3.4 read literally would give 360 here; coterminal angles are the same azimuth
    assert angles.angular_error(730, 10, period=360) == pytest.approx(0, abs=1e-9)
    assert angles.angular_error(-350, 10, period=360) == pytest.approx(0, abs=1e-9)


def test_cos_sin_loss():
    assert angles.cos_sin_loss(1.0, 1.0) == 0.0
    assert angles.cos_sin_loss(0.3 + 2 * np.pi, 0.3) == pytest.approx(0, abs=1e-24)
    assert angles.cos_sin_loss(0.0, np.pi) == pytest.approx(4)
    assert angles.cos_sin_loss(0.0, np.pi / 2) == pytest.approx(2)
    np.testing.assert_allclose(angles.cos_sin_loss([0.0, 1.0], [np.pi / 3, 1.0]), [1.0, 0.0], atol=1e-15)


def test_quaternion_loss_is_sign_and_scale_invariant():
    q = np.array([0.2, -0.4, 0.5, 0.7])
    q = q / np.linalg.norm(q)
    assert angles.quaternion_loss(q, q) == pytest.approx(0, abs=1e-15)
    assert angles.quaternion_loss(-q, q) == pytest.approx(0, abs=1e-15)
    assert angles.quaternion_loss(-3 * q, q) == pytest.approx(0, abs=1e-15)


def test_quaternion_loss_hand_values():
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    a = np.radians(60)
    # ||q* - q|| = 2 sin(a / 2) = 1 for quaternions 60 degrees apart on the sphere
    assert angles.quaternion_loss([np.cos(a), np.sin(a), 0, 0], identity) == pytest.approx(1.0)
    assert angles.quaternion_loss([0.0, 1.0, 0, 0], identity) == pytest.approx(np.sqrt(2))
    losses = angles.quaternion_loss([[1, 0, 0, 0], [0, 0, 1, 0]], [identity, identity])
    np.testing.assert_allclose(losses, [0, np.sqrt(2)])


def test_quaternion_matrix_conversions_match_scipy():
    rotations = Rotation.random(200, random_state=1)
    q_wxyz = rotations.as_quat()[:, [3, 0, 1, 2]]  # scipy is scalar-last
    np.testing.assert_allclose(angles.quat_to_matrix(q_wxyz), rotations.as_matrix(), atol=1e-12)
    q = angles.matrix_to_quat(rotations.as_matrix())
    assert np.all(q[:, 0] >= 0)
    np.testing.assert_allclose(q, np.where(q_wxyz[:, :1] < 0, -q_wxyz, q_wxyz), atol=1e-12)


def test_matrix_to_quat_handles_half_turns_and_identity():
    for axis in ("x", "y", "z"):
        R = Rotation.from_euler(axis, 180, degrees=True).as_matrix()
        np.testing.assert_allclose(angles.quat_to_matrix(angles.matrix_to_quat(R)), R, atol=1e-12)
    np.testing.assert_allclose(angles.matrix_to_quat(np.eye(3)), [1, 0, 0, 0])


def test_rotation_and_quaternion_angles_agree():
    a, b = Rotation.random(100, random_state=2), Rotation.random(100, random_state=3)
    reference = (a.inv() * b).magnitude()
    np.testing.assert_allclose(angles.rotation_angle(a.as_matrix(), b.as_matrix()), reference, atol=1e-12)
    qa, qb = a.as_quat()[:, [3, 0, 1, 2]], b.as_quat()[:, [3, 0, 1, 2]]
    np.testing.assert_allclose(angles.quaternion_angle(qa, qb), reference, atol=1e-12)
    np.testing.assert_allclose(angles.quaternion_angle(qa, -qb), reference, atol=1e-12)
    assert angles.quaternion_angle(qa[0], -qa[0]) == pytest.approx(0, abs=1e-15)
    two_radians = Rotation.from_rotvec([0, 0, 2.0]).as_matrix()
    assert angles.rotation_angle(np.eye(3), two_radians) == pytest.approx(2.0)
