"""User mesh folders: both layouts, the canonical frame, parts, materials and the errors."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from assets.folder import SHAPENET_SYNSETS, MeshFolder, MeshFolderError, frame_rotation
from assets.procedural import CATEGORIES, AssetError
from assets.procedural.asset import Asset
from assets.procedural.materials import Material


def _colored(mesh: trimesh.Trimesh, rgba: tuple[int, int, int, int], name: str) -> trimesh.Trimesh:
    material = trimesh.visual.material.PBRMaterial(name=name, baseColorFactor=rgba, roughnessFactor=0.25)
    mesh.visual = trimesh.visual.TextureVisuals(material=material)
    return mesh


def _mug_like_y_up() -> trimesh.Scene:
    """A ShapeNet-style (y up, front -z) object: a tall body along y, a handle sticking out to
    -z (the front) and a thin fin towards +x (ShapeNet's right, our -y)."""
    body = trimesh.creation.box((0.2, 1.0, 0.4))                              # tall along y
    handle = trimesh.creation.box((0.1, 0.2, 0.3))
    handle.apply_translation((0.0, 0.1, -0.35))                               # towards -z
    fin = trimesh.creation.box((0.3, 0.1, 0.1))
    fin.apply_translation((0.25, 0.0, 0.0))                                   # towards +x
    return trimesh.Scene({"body": _colored(body, (255, 0, 0, 255), "red"),
                          "handle": _colored(handle, (0, 0, 255, 255), "blue"),
                          "fin": _colored(fin, (0, 255, 0, 255), "green")})


@pytest.fixture
def shapenet(tmp_path):
    root = tmp_path / "shapenet"
    models = {"03797390": ["b_mug", "a_mug"], "03001627": ["chair0"], "99999999": ["unmapped"]}
    for synset, ids in models.items():
        for model_id in ids:
            folder = root / synset / model_id / "models"
            folder.mkdir(parents=True)
            _mug_like_y_up().export(folder / "model_normalized.obj")
    (root / "03797390" / "empty_model").mkdir()  # no models/ inside: not an instance
    return root


@pytest.fixture
def generic(tmp_path):
    root = tmp_path / "generic"
    mug = root / "mug"
    mug.mkdir(parents=True)
    trimesh.creation.box((0.1, 0.2, 0.3)).export(mug / "c_box.ply")
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    sphere.apply_translation((5.0, -3.0, 2.0))
    sphere.export(mug / "a_sphere.obj")
    _mug_like_y_up().export(mug / "b_scene.glb")
    (mug / "notes.txt").write_text("not a mesh")
    (root / "empty").mkdir()
    return root


def test_shapenet_layout_maps_synsets_and_sorts_model_ids(shapenet):
    folder = MeshFolder(shapenet)
    assert folder.layout == "shapenet"
    assert folder.categories == ("chair", "mug")
    assert folder.count("mug") == 2
    assert [p.parts[-3] for p in folder.files("mug")] == ["a_mug", "b_mug"]


def test_shapenet_is_rotated_to_z_up_x_forward(shapenet):
    asset = MeshFolder(shapenet).make_object("mug", 0)
    assert isinstance(asset, Asset) and asset.category == "mug" and asset.instance == 0
    np.testing.assert_allclose(asset.bounds.mean(0), 0.0, atol=1e-12)
    # The body was 1.0 tall along y: now along z. Depth along z (0.4 + handle) is now along x.
    # OBJ parts are the material groups: red body, blue handle, green fin.
    np.testing.assert_allclose(asset.part("red").mesh.extents, [0.4, 0.2, 1.0], atol=1e-12)
    centre = asset.part("red").mesh.bounds.mean(0)
    handle = asset.part("blue").mesh.bounds.mean(0) - centre
    fin = asset.part("green").mesh.bounds.mean(0) - centre
    np.testing.assert_allclose(handle, [0.35, 0.0, 0.1], atol=1e-12)    # front -z -> +x, up y -> z
    np.testing.assert_allclose(fin, [0.0, -0.25, 0.0], atol=1e-12)      # +x -> -y (right-handed)


def test_frame_rotation_is_proper_and_maps_up_and_forward():
    for up, forward in [("y", "-z"), ("z", "x"), ("y", "z"), ("-x", "y")]:
        r = frame_rotation(up, forward)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)
    r = frame_rotation("y", "-z")
    np.testing.assert_allclose(r @ [0, 1, 0], [0, 0, 1])
    np.testing.assert_allclose(r @ [0, 0, -1], [1, 0, 0])
    np.testing.assert_allclose(frame_rotation("z", "x"), np.eye(3))
    with pytest.raises(MeshFolderError, match="perpendicular"):
        frame_rotation("y", "-y")
    with pytest.raises(MeshFolderError, match="unknown axis"):
        frame_rotation("up", "x")


def test_parts_and_materials_come_from_the_file(shapenet):
    asset = MeshFolder(shapenet).make_object("mug", 1)
    assert sorted(p.name for p in asset.parts) == ["blue", "green", "red"]  # OBJ: one group per material
    colors = {p.name: p.material.color for p in asset.parts}
    assert colors == {"red": (1.0, 0.0, 0.0), "blue": (0.0, 0.0, 1.0), "green": (0.0, 1.0, 0.0)}
    assert asset.face_part.shape == (len(asset.mesh.faces),)


def test_glb_parts_keep_node_names_and_pbr_factors(generic):
    asset = MeshFolder(generic).make_object("mug", 1)  # b_scene.glb
    assert [p.name for p in asset.parts] == ["body", "fin", "handle"]
    assert asset.part("handle").material.color == (0.0, 0.0, 1.0)
    assert asset.part("body").material.roughness == pytest.approx(0.25, abs=1e-6)
    # Generic meshes are not rotated by default: the body stays tall along y.
    np.testing.assert_allclose(asset.part("body").mesh.extents, [0.2, 1.0, 0.4], atol=1e-6)


def test_generic_layout_sorts_files_and_centres(generic):
    folder = MeshFolder(generic)
    assert folder.layout == "generic"
    assert folder.categories == ("mug",)  # "empty" has no meshes
    assert [p.name for p in folder.files("mug")] == ["a_sphere.obj", "b_scene.glb", "c_box.ply"]
    sphere = folder.make_object("mug", 0)
    np.testing.assert_allclose(sphere.bounds.mean(0), 0.0, atol=1e-12)  # was centred at (5, -3, 2)
    assert [p.name for p in sphere.parts] == ["body"]
    assert sphere.diameter == pytest.approx(1.0, rel=1e-6)
    box = folder.make_object("mug", 2)
    assert box.parts[0].material == Material((0.6, 0.6, 0.6))  # no colour in the file: default grey
    assert box.diameter == pytest.approx(np.linalg.norm([0.1, 0.2, 0.3]))


def test_keypoints_lie_on_the_surface_and_are_deterministic(generic):
    folder = MeshFolder(generic)
    a, b = folder.make_object("mug", 2, seed=3), MeshFolder(generic).make_object("mug", 2, seed=3)
    assert a.keypoints.shape == (9, 3)
    np.testing.assert_array_equal(a.keypoints, b.keypoints)
    np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    np.testing.assert_allclose(a.keypoints[8], 0.0, atol=1e-12)
    # Every keypoint of an axis-aligned box lies on one of its six faces (PLY stores float32).
    half = np.array([0.05, 0.1, 0.15])
    on_face = np.isclose(np.abs(a.keypoints[:8]), half, atol=1e-7).any(axis=1)
    inside = (np.abs(a.keypoints[:8]) <= half + 1e-7).all(axis=1)
    assert on_face.all() and inside.all()
    assert not np.array_equal(a.keypoints, folder.make_object("mug", 2, seed=4).keypoints)


def test_scale_and_normalize(generic):
    box = MeshFolder(generic, scale=0.001).make_object("mug", 2)
    np.testing.assert_allclose(box.extents, [0.0001, 0.0002, 0.0003], rtol=1e-6)
    unit = MeshFolder(generic, scale=0.001).make_object("mug", 2, normalize=True)
    assert np.linalg.norm(unit.extents) == pytest.approx(1.0)
    assert unit.diameter == pytest.approx(1.0)
    turned = MeshFolder(generic, frame=("y", "x")).make_object("mug", 2)
    np.testing.assert_allclose(turned.extents, [0.1, 0.3, 0.2], atol=1e-7)  # y up -> z


def test_shapenet_map_covers_the_library_categories():
    assert len(SHAPENET_SYNSETS) == 35 and len(set(SHAPENET_SYNSETS.values())) == 35
    assert SHAPENET_SYNSETS["02691156"] == "airplane" and SHAPENET_SYNSETS["03797390"] == "mug"
    assert SHAPENET_SYNSETS["03001627"] == "chair" and SHAPENET_SYNSETS["02958343"] == "car"
    assert set(CATEGORIES) <= set(SHAPENET_SYNSETS.values())


def test_errors_are_one_line_asset_errors(tmp_path, generic, shapenet):
    cases = [
        (lambda: MeshFolder(tmp_path / "missing"), "does not exist"),
        (lambda: MeshFolder(generic).make_object("chair", 0), "no category 'chair'"),
        (lambda: MeshFolder(shapenet).make_object("unmapped", 0), "no category 'unmapped'"),
        (lambda: MeshFolder(generic).make_object("mug", 3), "out of range: 'mug' has 3 meshes"),
        (lambda: MeshFolder(generic).make_object("mug", -1), "non-negative"),
        (lambda: MeshFolder(generic).make_object("mug", 0, seed=-2), "non-negative"),
        (lambda: MeshFolder(generic, layout="zip"), "unknown mesh folder layout"),
        (lambda: MeshFolder(generic, scale=0.0), "positive"),
    ]
    for call, message in cases:
        with pytest.raises(MeshFolderError, match=message) as info:
            call()
        assert isinstance(info.value, AssetError) and "\n" not in str(info.value)


def test_texture_images_give_their_mean_linear_colour(tmp_path):
    from PIL import Image

    (tmp_path / "mug").mkdir()
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    uv = np.random.default_rng(0).random((len(box.vertices), 2))
    image = Image.fromarray(np.full((8, 8, 3), (188, 0, 0), np.uint8))
    box.visual = trimesh.visual.TextureVisuals(uv=uv, image=image)
    box.export(tmp_path / "mug" / "textured.obj")
    color = MeshFolder(tmp_path).make_object("mug", 0).parts[0].material.color
    np.testing.assert_allclose(color, [0.5, 0.0, 0.0], atol=0.003)  # sRGB 188 is linear 0.5


def test_unreadable_mesh_is_an_asset_error(tmp_path):
    (tmp_path / "mug").mkdir()
    (tmp_path / "mug" / "broken.ply").write_bytes(b"ply\nformat nonsense\n")
    with pytest.raises(MeshFolderError, match="broken.ply"):
        MeshFolder(tmp_path).make_object("mug", 0)
