"""The object model, Open3D's registration as SA6D uses it, and the selector's crops and rotations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from baselines.sa6d import clouds, registration, selector
from benchmarks.metrics.pose import rotation_error

K = np.array([[120.0, 0, 64], [0, 120.0, 48], [0, 0, 1]])


def _box_surface(n: int = 4000, extents=(0.1, 0.05, 0.03), seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    ext = np.asarray(extents)
    p = rng.uniform(-1, 1, (n, 3)) * ext
    axis = rng.integers(0, 3, n)
    p[np.arange(n), axis] = np.sign(rng.uniform(-1, 1, n)) * ext[axis]
    return p


def test_back_projection_inverts_the_projection():
    depth = np.zeros((96, 128), np.float32)
    depth[10, 20], depth[50, 100] = 0.5, 1.25
    points = clouds.back_project(depth, K)
    uvw = points @ K.T
    assert np.allclose(uvw[:, :2] / uvw[:, 2:], [[20, 10], [100, 50]])
    assert np.allclose(points[:, 2], [0.5, 1.25])
    assert np.allclose(clouds.xyz_map(depth, K)[:, 50, 100], points[1])


def test_the_diameter_is_the_largest_distance():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) * 0.1
    assert clouds.diameter_of(cube) == pytest.approx(0.1 * np.sqrt(3))
    assert clouds.diameter_of(np.array([[0, 0, 0], [0.2, 0, 0], [0.1, 0, 0]])) == pytest.approx(0.2)  # flat


def test_the_object_model_keeps_what_several_references_see():
    """Two views of a square patch in the object frame, each with a spurious point of its own: the
    patch is in both, the spurious points in one, and the density filter drops them."""
    Rs = np.stack([np.eye(3), Rotation.from_euler("z", 30, degrees=True).as_matrix()])
    ts = np.array([[0.0, 0.0, 0.5], [0.01, 0.0, 0.6]])
    depths, masks = [], []
    side = np.linspace(-0.02, 0.02, 9)
    patch = np.stack(np.meshgrid(side, side, [0.0]), -1).reshape(-1, 3)
    for R, t, spurious in zip(Rs, ts, ([0.05, 0.05, 0.1], [-0.05, 0.04, -0.1]), strict=True):
        cam = np.vstack([patch, spurious]) @ R.T + t
        uvw = cam @ K.T
        uv = np.round(uvw[:, :2] / uvw[:, 2:]).astype(int)
        depth = np.zeros((96, 128), np.float32)
        depth[uv[:, 1], uv[:, 0]] = cam[:, 2]
        depths.append(depth)
        masks.append(depth > 0)
    model = clouds.object_model(np.stack(depths), np.stack([K, K]), Rs, ts, np.stack(masks), 0.01, 2)
    assert len(model) > 0 and np.abs(model[:, :2]).max() < 0.03 and np.abs(model[:, 2]).max() < 0.01
    everything = clouds.object_model(np.stack(depths), np.stack([K, K]), Rs, ts, np.stack(masks), 0.01, 1)
    assert np.abs(everything).max() > 0.04  # without the filter the spurious points stay


def test_global_registration_and_icp_recover_a_pose():
    model = _box_surface()
    R = Rotation.from_euler("xyz", [20, 40, 10], degrees=True).as_matrix()
    t = np.array([0.05, -0.02, 0.6])
    scene = model @ R.T + t
    found = registration.global_registration(model, scene, 0.23)
    assert found is not None and np.linalg.norm(found[:3, 3] - t) < 0.01
    initial = np.eye(4)
    initial[:3, :3] = Rotation.from_euler("xyz", [30, 30, 0], degrees=True).as_matrix()
    initial[:3, 3] = t + 0.01
    refined, fitness = registration.icp(model, scene, initial, 0.23)
    assert fitness > 0.9 and np.linalg.norm(refined[:3, 3] - t) < 1e-3
    assert np.degrees(rotation_error(refined[:3, :3], R)) < 1
    far = np.eye(4)
    far[:3, 3] = t + [0.0, 0.0, 2.0]  # nothing to fit there: ICP may not wander off
    assert np.allclose(registration.icp(model, scene, far, 0.23)[0], far)


def _render(points: np.ndarray, colours: np.ndarray, R: np.ndarray, t: np.ndarray) -> np.ndarray:
    cam = points @ R.T + t
    uvw = cam @ K.T
    uv = np.round(uvw[:, :2] / uvw[:, 2:]).astype(int)
    image = np.zeros((96, 128, 3), np.uint8)
    image[uv[:, 1], uv[:, 0]] = colours
    return image


def test_the_selector_turns_the_best_reference_about_the_optical_axis():
    """An asymmetric planar pattern facing the camera; the query is the reference pose turned 90
    degrees about the camera's z axis: the selector's rotation is that, to its 45-degree step."""
    rng = np.random.default_rng(0)
    xy = rng.uniform(-0.05, 0.05, (3000, 2))
    keep = (xy[:, 0] < 0) | (xy[:, 1] < -0.02)  # an L
    points = np.column_stack([xy[keep], np.zeros(keep.sum())])
    colours = np.where(points[:, :1] < -0.03, [255, 40, 40], [40, 200, 90]).astype(np.uint8)
    t = np.array([0.0, 0.0, 0.6])
    R_ref = np.eye(3)
    R_query = selector.rotate_z(np.pi / 2) @ R_ref
    crops = selector.reference_crops(_render(points, colours, R_ref, t)[None], K[None], t[None], 0.15)
    bank = selector.reference_bank(crops)
    query = selector.crop(_render(points, colours, R_query, t), *selector.crop_box(K, t, 0.15))
    assert np.degrees(rotation_error(selector.select(query, bank, R_ref[None])[0], R_query)) < 1
    assert selector.select(query, bank, R_ref[None], 3).shape == (3, 3, 3)


def test_a_box_and_its_translation_are_inverse():
    t = np.array([0.1, -0.05, 0.8])
    u, v, s = selector.crop_box(K, t, 0.2)
    assert s == pytest.approx(0.2 * 120 / 0.8)
    assert np.allclose(selector.translation_from_box(K, u, v, s, 0.2), t)
