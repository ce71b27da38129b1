import numpy as np
import pytest
from scipy.spatial.distance import cdist
from scipy.spatial.transform import Rotation

from benchmarks.metrics import pose


def _rot(axis: str, degrees: float) -> np.ndarray:
    return Rotation.from_euler(axis, degrees, degrees=True).as_matrix()


def _cylinder(radius=0.03, height=0.1, around=16, levels=5) -> np.ndarray:
    """Points on a cylinder about z; an even count around so a half turn maps the set onto itself."""
    angles = np.arange(around) * 2 * np.pi / around
    z = np.linspace(-height / 2, height / 2, levels)
    a, zz = np.meshgrid(angles, z)
    return np.stack([radius * np.cos(a), radius * np.sin(a), zz], axis=-1).reshape(-1, 3)


def _random_poses(n, seed):
    rng = np.random.default_rng(seed)
    R = Rotation.random(n, random_state=seed).as_matrix()
    t = rng.uniform(-0.3, 0.3, (n, 3)) + [0, 0, 1.0]
    return R, t


def _add_loop(R_est, t_est, R_gt, t_gt, pts):
    return np.array([np.mean(np.linalg.norm((pts @ Re.T + te) - (pts @ Rg.T + tg), axis=1))
                     for Re, te, Rg, tg in zip(R_est, t_est, R_gt, t_gt, strict=True)])


def _add_s_loop(R_est, t_est, R_gt, t_gt, pts):
    # thesis Eq. 4.11: for each point under the estimate, the closest point under the truth
    return np.array([cdist(pts @ Re.T + te, pts @ Rg.T + tg).min(axis=1).mean()
                     for Re, te, Rg, tg in zip(R_est, t_est, R_gt, t_gt, strict=True)])


def test_identity_pose_has_zero_error():
    pts = _cylinder()
    R, t = np.eye(3), np.array([0.1, -0.2, 0.8])
    assert pose.add(R, t, R, t, pts) == 0.0
    assert pose.add_s(R, t, R, t, pts) == 0.0
    assert pose.rotation_error(R, R) == 0.0
    assert pose.translation_error(t, t) == 0.0


def test_one_centimetre_translation_gives_add_of_one_centimetre():
    pts = _cylinder()
    R = Rotation.from_euler("xyz", [30, 20, 10], degrees=True).as_matrix()
    t = np.array([0.0, 0.0, 1.0])
    assert pose.add(R, t + [0.01, 0, 0], R, t, pts) == pytest.approx(0.01, abs=1e-12)
    assert pose.translation_error(t + [0, 0.01, 0], t) == pytest.approx(0.01, abs=1e-15)


def test_half_turn_about_the_cylinder_axis_is_large_for_add_and_zero_for_add_s():
    pts, radius = _cylinder(radius=0.03), 0.03
    t = np.array([0.0, 0.0, 1.0])
    R_gt = _rot("x", 20)
    R_est = R_gt @ _rot("z", 180)  # the same shape: a symmetric object looks unchanged
    # every point moves to the opposite side of its circle: distance 2 r
    assert pose.add(R_est, t, R_gt, t, pts) == pytest.approx(2 * radius, rel=1e-9)
    assert pose.add_s(R_est, t, R_gt, t, pts) == pytest.approx(0.0, abs=1e-12)
    assert pose.add_or_adds(R_est, t, R_gt, t, pts, symmetric=True) == pytest.approx(0.0, abs=1e-12)
    assert pose.add_or_adds(R_est, t, R_gt, t, pts, symmetric=False) == pytest.approx(2 * radius, rel=1e-9)


def test_batched_add_matches_a_per_pose_loop():
    pts = np.random.default_rng(3).normal(0, 0.05, (257, 3))
    R_est, t_est = _random_poses(300, 1)
    R_gt, t_gt = _random_poses(300, 2)
    batched = pose.add(R_est, t_est, R_gt, t_gt, pts)
    assert batched.shape == (300,)
    np.testing.assert_allclose(batched, _add_loop(R_est, t_est, R_gt, t_gt, pts), rtol=1e-10, atol=1e-13)


def test_batched_add_matches_the_loop_for_small_errors_near_the_truth():
    # rounding of the expanded squares matters most when the errors are tiny
    pts = np.random.default_rng(4).normal(0, 0.05, (100, 3))
    R_gt, t_gt = _random_poses(50, 5)
    delta = Rotation.from_rotvec(np.random.default_rng(6).normal(0, 1e-4, (50, 3))).as_matrix()
    R_est, t_est = delta @ R_gt, t_gt + np.random.default_rng(7).normal(0, 1e-5, (50, 3))
    np.testing.assert_allclose(pose.add(R_est, t_est, R_gt, t_gt, pts),
                               _add_loop(R_est, t_est, R_gt, t_gt, pts), rtol=1e-6, atol=1e-10)


def test_batched_add_s_matches_a_brute_force_loop():
    pts = np.random.default_rng(8).normal(0, 0.05, (120, 3))
    R_est, t_est = _random_poses(40, 9)
    R_gt, t_gt = _random_poses(40, 10)
    t_est = t_gt + np.random.default_rng(11).normal(0, 0.02, (40, 3))
    batched = pose.add_s(R_est, t_est, R_gt, t_gt, pts)
    np.testing.assert_allclose(batched, _add_s_loop(R_est, t_est, R_gt, t_gt, pts), rtol=1e-12, atol=1e-15)
    assert np.all(batched <= pose.add(R_est, t_est, R_gt, t_gt, pts) + 1e-15)


def test_poses_broadcast_and_one_pose_gives_a_float():
    pts = _cylinder()
    R_est, t_est = _random_poses(7, 12)
    R_gt, t_gt = np.eye(3), np.array([0.0, 0.0, 1.0])
    batched = pose.add(R_est, t_est, R_gt, t_gt, pts)
    assert batched.shape == (7,)
    assert isinstance(pose.add(R_est[2], t_est[2], R_gt, t_gt, pts), float)
    assert pose.add(R_est[2], t_est[2], R_gt, t_gt, pts) == pytest.approx(batched[2], rel=1e-12)
    assert pose.add_s(R_est, t_est, R_gt, t_gt, pts).shape == (7,)
    assert pose.rotation_error(R_est, R_gt).shape == (7,)


def test_bad_shapes_are_rejected():
    with pytest.raises(ValueError):
        pose.add(np.eye(3), np.zeros(2), np.eye(3), np.zeros(3), _cylinder())
    with pytest.raises(ValueError):
        pose.add(np.eye(3), np.zeros(3), np.eye(3), np.zeros(3), np.zeros((5, 2)))


def test_add_accuracy_counts_errors_below_the_fraction_of_the_diameter():
    errors = [0.001, 0.009, 0.011, 0.029, 0.05]
    assert pose.add_accuracy(errors, 0.1, 0.1) == pytest.approx(2 / 5)
    assert pose.add_s_acc_01(errors, 0.1) == pytest.approx(2 / 5)
    assert pose.add_s_acc_03(errors, 0.1) == pytest.approx(4 / 5)
    # one diameter per pose: the last error is small for a 1 m object
    assert pose.add_accuracy(errors, [0.1, 0.1, 0.1, 0.1, 1.0], 0.1) == pytest.approx(3 / 5)


def test_rotation_error_is_the_angle_about_the_axis():
    for degrees in (0.5, 30, 90, 179.999):
        R = _rot("y", degrees) @ _rot("x", 10)
        assert np.degrees(pose.rotation_error(R, _rot("x", 10))) == pytest.approx(degrees, rel=1e-9)
        assert pose.rotation_error_deg(_rot("x", 10), R) == pytest.approx(degrees, rel=1e-9)
    # arccos((tr - 1) / 2) would lose this angle to rounding
    assert pose.rotation_error(Rotation.from_rotvec([1e-7, 0, 0]).as_matrix(), np.eye(3)) == pytest.approx(
        1e-7, rel=1e-6)


def test_rotation_error_matches_scipy_on_random_rotations():
    R_a, _ = _random_poses(100, 13)
    R_b, _ = _random_poses(100, 14)
    reference = (Rotation.from_matrix(R_a).inv() * Rotation.from_matrix(R_b)).magnitude()
    np.testing.assert_allclose(pose.rotation_error(R_a, R_b), reference, atol=1e-12)


def test_n_degree_m_centimetre_accuracy():
    t = np.array([0.0, 0.0, 1.0])
    cases = [(4, 0.04), (6, 0.01), (1, 0.06), (4, 0.03)]  # (rotation error in degrees, translation in m)
    R_est = np.stack([_rot("z", d) for d, _ in cases])
    t_est = np.stack([t + [e, 0, 0] for _, e in cases])
    R_gt = np.eye(3)
    assert pose.accuracy_5deg_5cm(R_est, t_est, R_gt, t) == pytest.approx(2 / 4)
    assert pose.accuracy_5deg_2cm(R_est, t_est, R_gt, t) == 0.0
    assert pose.accuracy_10deg_5cm(R_est, t_est, R_gt, t) == pytest.approx(3 / 4)
    assert pose.n_deg_m_cm_accuracy(R_est, t_est, R_gt, t, 2, 7) == pytest.approx(1 / 4)


def test_keypoint_offset_l1_sums_xyz_and_averages_the_keypoints():
    from benchmarks.metrics.pose import keypoint_offset_l1

    true = np.zeros((2, 9, 3))
    pred = true.copy()
    pred[0, 0] = [0.1, -0.2, 0.3]  # one keypoint of the first point off by 0.6 in L1
    pred[1] = 0.01  # every coordinate of the second point off by 0.01: 0.03 per keypoint
    np.testing.assert_allclose(keypoint_offset_l1(pred, true), [0.6 / 9, 0.03])


def test_keypoint_offset_l1_is_the_training_losss_offset_error():
    import torch

    from baselines.gaml.losses import offset_errors
    from benchmarks.metrics.pose import keypoint_offset_l1

    rng = np.random.default_rng(0)
    pred, true = rng.normal(size=(5, 9, 3)), rng.normal(size=(5, 9, 3))
    np.testing.assert_allclose(keypoint_offset_l1(pred, true),
                               offset_errors(torch.from_numpy(pred), torch.from_numpy(true)).numpy())
