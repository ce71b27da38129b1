"""The Cycles backend against the raster backend and against geometry worked out by hand.

Samples are kept at 4: masks, depth and normals come from each pixel's first sample, so they do
not depend on the sample count, and colour only needs to be good enough to see a texture.
"""

from __future__ import annotations

import dataclasses
import tempfile
from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("bpy")
pytest.importorskip("pyrender")

import trimesh  # noqa: E402
from scipy.ndimage import binary_dilation, binary_erosion  # noqa: E402

from assets.procedural import make_object  # noqa: E402
from assets.procedural.materials import Material  # noqa: E402
from assets.procedural.primitives import rotation  # noqa: E402
from generators.errors import UsageError  # noqa: E402
from generators.render import cycles, render  # noqa: E402
from generators.scene import Camera, Light, Scene, SceneObject, intrinsics, look_at, rigid  # noqa: E402

SAMPLES = 4
SUN = Light("directional", np.array([0.5, -1.0, 2.0]))


def _one_part(mesh: trimesh.Trimesh, material: Material) -> SimpleNamespace:
    """An asset-like object with a single part (all a renderer reads is ``.parts``)."""
    return SimpleNamespace(parts=[SimpleNamespace(name="part", mesh=mesh, material=material)])


def _square(K: np.ndarray, u: tuple[float, float], v: tuple[float, float], z: float) -> trimesh.Trimesh:
    """A two-sided square facing the camera at depth z whose edges project to the pixel
    coordinates u[0], u[1] and v[0], v[1] (camera frame)."""
    x = (np.asarray(u) - K[0, 2]) * z / K[0, 0]
    y = (np.asarray(v) - K[1, 2]) * z / K[1, 1]
    corners = np.array([[x[0], y[0], z], [x[1], y[0], z], [x[1], y[1], z], [x[0], y[1], z]])
    return trimesh.Trimesh(corners, [[0, 2, 1], [0, 3, 2], [0, 1, 2], [0, 2, 3]], process=False)


def _table_scene(size: int = 128) -> Scene:
    """A mug, a bottle and a camera (real sizes) about 1 m away, the mug partly hiding the bottle."""
    places = [("mug", (-0.07, -0.12, -0.05), 0.6), ("bottle", (0.0, 0.05, 0.0), 0.0),
              ("camera", (0.17, -0.02, -0.04), -0.5)]
    objects = [SceneObject(make_object(category, 0, seed=0), rigid(rotation(yaw, "z"), np.array(t)), i + 1)
               for i, (category, t, yaw) in enumerate(places)]
    eye, target = np.array([0.1, -0.95, 0.35]), np.array([0.03, 0.0, 0.0])
    camera = Camera(intrinsics(size, size, np.radians(30)), size, size, look_at(eye, target))
    return Scene(camera, objects, [SUN], background=(0.3, 0.3, 0.35))


@pytest.fixture(scope="module")
def table():
    scene = _table_scene()
    return scene, render(scene, "raster"), render(scene, "cycles", samples=SAMPLES)


def test_blender_stays_quiet_and_leaves_no_files(capfd, tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    scene = _table_scene(32)
    cycles.render(scene, samples=1)  # the first call in the process also imports bpy, looks for a GPU
    cycles.render(scene, samples=1, denoise=True)
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    assert list(tmp_path.iterdir()) == []


def test_frame_types(table):
    scene, _, frame = table
    h, w = scene.camera.height, scene.camera.width
    assert frame.rgb.shape == (h, w, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.shape == (h, w) and frame.depth.dtype == np.float32
    assert frame.instance.shape == (h, w) and frame.instance.dtype == np.uint16
    assert frame.alpha.shape == (h, w) and frame.alpha.dtype == np.uint8
    assert frame.normals.shape == (h, w, 3) and frame.normals.dtype == np.float32
    assert set(np.unique(frame.instance)) == {0, 1, 2, 3}
    background = frame.instance == 0
    assert (frame.depth[background] == 0).all() and (frame.normals[background] == 0).all()


def test_masks_match_raster(table):
    """Per-object IoU of the instance maps, no boundary band excluded (measured: 1.0 for all three)."""
    _, raster, frame = table
    for i in (1, 2, 3):
        a, b = raster.instance == i, frame.instance == i
        assert a.sum() > 300
        assert (a & b).sum() / (a | b).sum() >= 0.98, f"object {i}"


def test_depth_matches_raster(table):
    """Where both backends see the same object (measured: median 0.6 mm, about 1 m away)."""
    _, raster, frame = table
    same = (raster.instance == frame.instance) & (raster.instance > 0) & (raster.depth > 0)
    assert same.sum() > 2000
    assert 0.8 < frame.depth[same].mean() < 1.2
    assert np.median(np.abs(frame.depth[same] - raster.depth[same])) < 1e-3


def test_normals_face_the_camera(table):
    _, _, frame = table
    seen = frame.instance > 0
    assert np.allclose(np.linalg.norm(frame.normals[seen], axis=1), 1.0, atol=1e-3)
    assert (frame.normals[seen][:, 2] < 0.05).mean() > 0.99  # camera looks along +z: normals point back


def test_square_at_known_pose_covers_the_expected_pixels():
    """OpenCV convention: pixel (i, j) is centred on (u, v) = (i, j). A square with edges at
    known sub-pixel positions, seen by a rotated camera with an off-centre principal point, must
    cover exactly the pixel centres inside it, at its depth (z, not distance) and with its normal."""
    width, height, z = 64, 48, 1.2
    K = intrinsics(width, height, np.radians(40))
    K[0, 2], K[1, 2] = 30.3, 26.8
    world_to_camera = look_at(np.array([0.3, -1.0, 0.5]), np.array([0.0, 0.2, 0.1]))
    u, v = (5.4, 27.7), (8.6, 41.2)  # off-axis, so depth and distance differ by up to 7%
    mesh = _square(K, u, v, z).apply_transform(np.linalg.inv(world_to_camera))  # into the world frame
    scene = Scene(Camera(K, width, height, world_to_camera),
                  [SceneObject(_one_part(mesh, Material((0.5, 0.5, 0.5))), np.eye(4), 7)], [SUN],
                  background=(0.2, 0.4, 0.6))
    frame = cycles.render(scene, samples=SAMPLES)
    cols, rows = np.arange(width), np.arange(height)
    expected = ((cols >= u[0]) & (cols <= u[1]))[None, :] & ((rows >= v[0]) & (rows <= v[1]))[:, None]
    np.testing.assert_array_equal(frame.instance, np.where(expected, 7, 0))
    np.testing.assert_allclose(frame.depth[expected], z, atol=1e-4)
    np.testing.assert_allclose(frame.normals[expected] - [0.0, 0.0, -1.0], 0.0, atol=1e-4)
    near = binary_dilation(expected, iterations=1)  # the antialiased edge: partly covered pixels
    assert (frame.alpha[binary_erosion(expected)] == 255).all() and (frame.alpha[~near] == 0).all()
    np.testing.assert_array_equal(frame.rgb[~near], np.full(((~near).sum(), 3), [51, 102, 153]))


def test_object_projects_where_its_pose_says():
    """A procedural object at a known pose: its silhouette spans the projection of its vertices."""
    asset = make_object("mug", 1, seed=0)
    pose = rigid(rotation(0.8, "z") @ rotation(0.4, "x"), np.array([0.05, 0.02, 0.03]))
    eye = np.array([0.2, -0.9, 0.3])
    camera = Camera(intrinsics(96, 96, np.radians(25)), 96, 96, look_at(eye, np.zeros(3)))
    scene = Scene(camera, [SceneObject(asset, pose, 1)], [SUN])
    frame = cycles.render(scene, samples=SAMPLES)
    points = np.asarray(asset.mesh.vertices) @ pose[:3, :3].T + pose[:3, 3]
    uv = camera.project(points)
    rows, cols = np.nonzero(frame.instance == 1)
    np.testing.assert_allclose([cols.min(), rows.min()], uv.min(axis=0), atol=1.0)
    np.testing.assert_allclose([cols.max(), rows.max()], uv.max(axis=0), atol=1.0)
    centre = np.round(scene.project_origin(0)).astype(int)
    assert frame.instance[centre[1], centre[0]] == 1


def _box_frames(material: Material):
    eye = np.array([0.6, -0.8, 0.4])
    camera = Camera(intrinsics(96, 96, np.radians(30)), 96, 96, look_at(eye, np.zeros(3)))
    asset = _one_part(trimesh.creation.box((0.2, 0.2, 0.2)), material)
    scene = Scene(camera, [SceneObject(asset, np.eye(4), 1)], [SUN])
    return render(scene, "raster"), cycles.render(scene, samples=SAMPLES)


def test_patterned_material_shows_its_texture():
    """A red/blue checker: both colours on the box, laid out as the raster backend lays them out."""
    raster, frame = _box_frames(Material((0.8, 0.1, 0.1), (0.1, 0.1, 0.8), "checker", texture_scale=0.1))
    seen = (frame.instance == 1) & (raster.instance == 1)
    pixels = frame.rgb[seen].astype(float)
    redness = pixels[:, 0] - pixels[:, 2]
    assert pixels.std(axis=0)[[0, 2]].min() > 30
    assert (redness > 60).mean() > 0.25 and (redness < -60).mean() > 0.25
    assert np.corrcoef(redness, raster.rgb[seen][:, 0].astype(float) - raster.rgb[seen][:, 2])[0, 1] > 0.9


def test_texture_colour_space_matches_the_base_colour():
    """A texture baked (sRGB) from a linear colour renders as that colour given as Base Color."""
    colour = (0.6, 0.3, 0.1)
    _, solid = _box_frames(Material(colour))
    _, textured = _box_frames(Material(colour, colour, "stripes"))
    seen = (solid.instance == 1) & (textured.instance == 1)
    difference = solid.rgb[seen].astype(float).mean(axis=0) - textured.rgb[seen].astype(float).mean(axis=0)
    assert np.abs(difference).max() < 2.0


def test_image_background_is_composited_behind_the_objects(table):
    scene, _, _ = table
    image = np.random.default_rng(0).integers(0, 256, (scene.camera.height, scene.camera.width, 3), np.uint8)
    scene = dataclasses.replace(scene, background=image)
    frame = cycles.render(scene, samples=1)
    empty = frame.alpha == 0
    assert empty.mean() > 0.5
    np.testing.assert_array_equal(frame.rgb[empty], scene.background[empty])
    assert (frame.alpha[frame.instance > 0] > 0).all()


def test_usage_errors():
    scene = _table_scene(16)
    with pytest.raises(UsageError, match="device"):
        cycles.render(scene, samples=1, device="tpu")
    with pytest.raises(UsageError, match="samples"):
        cycles.render(scene, samples=0)
    scene.camera.K = np.array([[20.0, 0, 8], [0, 25.0, 8], [0, 0, 1]])
    with pytest.raises(UsageError, match="square pixels"):
        cycles.render(scene, samples=1)
