"""Baked material textures: the pattern each kind promises, tiling, UVs and determinism."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from assets.procedural import make_object
from assets.procedural import primitives as P
from assets.procedural.materials import TEXTURES, Material
from assets.procedural.textures import bake, fractal_noise, srgb8, textured_mesh, uv_unwrap

RED, BLUE = (0.8, 0.1, 0.05), (0.05, 0.2, 0.9)


def _material(texture: str, scale: float = 0.02) -> Material:
    return Material(RED, None if texture == "solid" else BLUE, texture, scale, roughness=0.3, metallic=0.1)


def _share(image: np.ndarray, color: tuple[float, float, float]) -> float:
    return float((image == srgb8(color)).all(-1).mean())


def test_srgb_encoding_matches_the_standard_curve():
    np.testing.assert_array_equal(srgb8([0.0, 1.0, 0.5]), [0, 255, 188])
    assert srgb8((0.002, 0.002, 0.002))[0] == round(255 * 12.92 * 0.002)


@pytest.mark.parametrize("texture", TEXTURES)
def test_bake_is_uint8_square_and_deterministic(texture):
    image = bake(_material(texture), 64)
    assert image.shape == (64, 64, 3) and image.dtype == np.uint8 and image.flags.c_contiguous
    np.testing.assert_array_equal(image, bake(_material(texture), 64))


def test_solid_is_constant():
    image = bake(_material("solid"))
    assert image.shape == (256, 256, 3)
    assert _share(image, RED) == 1.0


def test_checker_has_two_colours_in_equal_share_in_2x2_squares():
    image = bake(_material("checker"), 128)
    assert _share(image, RED) == 0.5 and _share(image, BLUE) == 0.5
    quarter = image[:64, :64]
    assert (quarter == quarter[0, 0]).all()
    assert not (image[:64, 64:] == quarter[0, 0]).all(-1).any()  # the neighbouring square differs
    np.testing.assert_array_equal(image[:64, :64], image[64:, 64:])


def test_stripes_are_two_horizontal_bands_per_period():
    image = bake(_material("stripes"), 128)
    assert _share(image, RED) == 0.5 and _share(image, BLUE) == 0.5
    assert (image == image[:, :1]).all()  # constant along u: bands across v
    # v = 0 is the bottom row: the first half period (bottom) is `color`.
    assert _share(image[64:], RED) == 1.0 and _share(image[:64], BLUE) == 1.0


def test_two_tone_is_color_below_color2_above():
    image = bake(_material("two-tone"), 64)
    assert _share(image[32:], RED) == 1.0 and _share(image[:32], BLUE) == 1.0


def test_noise_blends_the_two_colours_and_tiles():
    image = bake(_material("noise")).astype(np.float64)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 50
    lo, hi = np.minimum(srgb8(RED), srgb8(BLUE)), np.maximum(srgb8(RED), srgb8(BLUE))
    assert (image >= lo - 1).all() and (image <= hi + 1).all()
    assert image.std(axis=(0, 1)).min() > 5.0
    # Seamless: the step across the wrap-around edge is like a step between neighbours.
    inner = np.abs(np.diff(image, axis=1)).mean()
    assert np.abs(image[:, 0] - image[:, -1]).mean() < 3.0 * inner
    assert np.abs(image[0] - image[-1]).mean() < 3.0 * np.abs(np.diff(image, axis=0)).mean()
    # Another material, other noise.
    other = bake(Material(RED, BLUE, "noise", 0.03)).astype(np.float64)
    assert np.abs(image - other).mean() > 5.0


def test_fractal_noise_is_periodic_in_unit_range():
    noise = fractal_noise(np.random.default_rng(0), (48, 64), cells=4, octaves=3)
    assert noise.shape == (48, 64) and noise.min() == 0.0 and noise.max() == 1.0
    again = fractal_noise(np.random.default_rng(0), (48, 64), cells=4, octaves=3)
    np.testing.assert_array_equal(noise, again)
    assert not np.array_equal(noise, fractal_noise(np.random.default_rng(1), (48, 64), 4, 3))


def test_bake_rejects_odd_sizes():
    with pytest.raises(ValueError, match="even"):
        bake(_material("checker"), 33)


def test_box_uvs_project_each_face_along_its_axis():
    box = P.box((0.2, 0.4, 0.6))  # every face has its own vertices: nothing to split
    material = _material("checker", scale=0.1)
    mesh, uv = uv_unwrap(box, material)
    assert uv.shape == (len(mesh.vertices), 2) == (24, 2)
    np.testing.assert_array_equal(mesh.faces.shape, box.faces.shape)
    faces_top = np.isclose(mesh.vertices[mesh.faces][:, :, 2], 0.3).all(1)
    faces_side = np.isclose(mesh.vertices[mesh.faces][:, :, 0], 0.1).all(1)
    assert faces_top.sum() == 2 and faces_side.sum() == 2
    # Top: (x, y) / scale; +x side: (y, z) / scale.
    v_top = np.unique(mesh.faces[faces_top])
    np.testing.assert_allclose(uv[v_top], mesh.vertices[v_top][:, :2] / 0.1)
    v_side = np.unique(mesh.faces[faces_side])
    np.testing.assert_allclose(uv[v_side], mesh.vertices[v_side][:, 1:] / 0.1)
    # Same surface position, same triangles: the geometry is unchanged.
    np.testing.assert_allclose(mesh.vertices[mesh.faces], box.vertices[box.faces])


def test_shared_vertices_are_split_at_projection_seams():
    cylinder = P.cylinder(0.05, 0.1, segments=16)
    mesh, uv = uv_unwrap(cylinder, _material("stripes", 0.02))
    assert len(mesh.vertices) > len(cylinder.vertices)
    assert uv.shape == (len(mesh.vertices), 2) and np.isfinite(uv).all()
    np.testing.assert_allclose(mesh.vertices[mesh.faces], cylinder.vertices[cylinder.faces])
    # Each face's three corners agree on one projection (no stretched triangles).
    a, b, c = (mesh.vertices[mesh.faces[:, i]] for i in range(3))
    axis = np.argmax(np.abs(np.cross(b - a, c - a)), axis=1)
    planes = np.array([[1, 2], [0, 2], [0, 1]])[axis]
    for corner in range(3):
        expected = np.take_along_axis(mesh.vertices[mesh.faces[:, corner]], planes, axis=1) / 0.02
        np.testing.assert_allclose(uv[mesh.faces[:, corner]], expected)


def test_two_tone_uvs_map_height_to_v():
    box = P.translate(P.box((0.1, 0.1, 0.4)), (0.0, 0.0, 1.0))
    mesh, uv = uv_unwrap(box, _material("two-tone"))
    assert mesh is box and uv.shape == (len(box.vertices), 2)
    z = box.vertices[:, 2]
    np.testing.assert_allclose(uv[z == z.min(), 1], 0.25)
    np.testing.assert_allclose(uv[z == z.max(), 1], 0.75)
    np.testing.assert_allclose(uv[:, 0], 0.5)


def test_textured_mesh_carries_image_and_factors():
    part = make_object("mug", 0).parts[0]
    material = _material("checker", 0.01)
    mesh = textured_mesh(part.mesh, material, size=32)
    assert isinstance(mesh.visual, trimesh.visual.TextureVisuals)
    assert mesh.visual.uv.shape == (len(mesh.vertices), 2)
    pbr = mesh.visual.material
    np.testing.assert_array_equal(np.asarray(pbr.baseColorTexture), bake(material, 32))
    assert pbr.roughnessFactor == pytest.approx(0.3) and pbr.metallicFactor == pytest.approx(0.1)
