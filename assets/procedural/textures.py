"""Baking a `Material` into a texture image and UV coordinates, for every renderer alike.

The raster (pyrender) and Cycles (bpy) backends are handed the same two things per part:

    image = bake(part.material)                      # (256, 256, 3) uint8, sRGB
    mesh, uv = uv_unwrap(part.mesh, part.material)    # uv: (len(mesh.vertices), 2)
    textured = textured_mesh(part.mesh, part.material)  # both, as a trimesh with a PBR material

Conventions:

- The image is one period of the pattern in each direction and tiles seamlessly (sample it with
  wrap mode "repeat"); one UV unit is ``material.texture_scale`` metres of surface.
- UVs follow trimesh/OpenGL: origin at the image's bottom-left, v up (image row 0 is v = 1).
- Pixels are sRGB-encoded (as glTF's ``baseColorTexture`` and Blender's default image colour
  space expect); `Material` colours are linear, so the base colour factor stays white.
- Projection is box-style: each face is projected along the axis its normal is closest to,
  onto the other two axes ((y, z), (x, z) or (x, y)), so sides carry z as v and stripes run
  horizontally around an upright part. Vertices shared by faces that project along different
  axes are split (keeping their original normals for smooth shading). A "two-tone" material
  instead maps height to v: the lower half of the part gets ``color``, the upper ``color2``.
- Everything is a pure function of its arguments: the noise of a "noise" material is seeded by
  the material's own values, so the same material bakes to the same bytes.
"""

from __future__ import annotations

import zlib

import numpy as np
import trimesh

from assets.procedural.materials import Material

TEXTURE_SIZE = 256

# Lattice cells per period of the coarsest noise octave, and the number of octaves.
_NOISE_CELLS = 2
_NOISE_OCTAVES = 4


def srgb8(color: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """Linear RGB in [0, 1] (..., 3) -> sRGB-encoded uint8."""
    c = np.clip(np.asarray(color, dtype=np.float64), 0.0, 1.0)
    encoded = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)
    return np.round(255.0 * encoded).astype(np.uint8)


def bake(material: Material, size: int = TEXTURE_SIZE) -> np.ndarray:
    """(size, size, 3) uint8 sRGB image of one period of ``material``'s pattern.

    solid: ``color`` everywhere. two-tone: lower half ``color``, upper half ``color2``.
    stripes: bands across v, half a period each (``color`` first, from v = 0). checker: 2 x 2
    squares per period. noise: fractal value noise blending the two colours (linearly, in
    linear RGB), coarsest features half a period across, tileable.
    """
    if size < 2 or size % 2:
        raise ValueError(f"texture size must be an even number >= 2, got {size!r}")
    # Pixel centres in UV, with v up: row 0 of `weight` is v near 0 (flipped at the end).
    t = (np.arange(size) + 0.5) / size
    u, v = np.meshgrid(t, t)
    kind = material.texture
    if kind == "solid":
        weight = np.zeros((size, size))
    elif kind == "two-tone":
        weight = (v >= 0.5).astype(np.float64)
    elif kind == "stripes":
        weight = (v % 1.0 >= 0.5).astype(np.float64)
    elif kind == "checker":
        weight = ((np.floor(2 * u) + np.floor(2 * v)) % 2).astype(np.float64)
    else:  # noise
        weight = fractal_noise(_material_rng(material), (size, size), _NOISE_CELLS, _NOISE_OCTAVES)
    second = material.color if material.color2 is None else material.color2
    linear = (1.0 - weight)[..., None] * np.asarray(material.color) + weight[..., None] * np.asarray(second)
    return np.ascontiguousarray(srgb8(linear)[::-1])


def fractal_noise(
    rng: np.random.Generator, shape: tuple[int, int], cells: int = 4, octaves: int = 4
) -> np.ndarray:
    """(H, W) float64 fractal value noise in [0, 1], periodic in both directions.

    Octave k has ``cells * 2**k`` lattice cells across each side (smoothstep-interpolated random
    values) and weight ``0.5**k``; the sum is rescaled to span [0, 1] exactly.
    """
    height, width = shape
    total = np.zeros((height, width))
    for k in range(octaves):
        n = cells * 2**k
        total += 0.5**k * _value_noise(rng.random((n, n)), height, width)
    lo, hi = total.min(), total.max()
    return (total - lo) / (hi - lo) if hi > lo else np.zeros_like(total)


def _value_noise(grid: np.ndarray, height: int, width: int) -> np.ndarray:
    n = grid.shape[0]

    def axis(count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = (np.arange(count) + 0.5) * n / count
        i = np.floor(x).astype(np.int64)
        f = x - i
        return i % n, (i + 1) % n, f * f * (3.0 - 2.0 * f)

    y0, y1, fy = axis(height)
    x0, x1, fx = axis(width)
    fy, fx = fy[:, None], fx[None, :]
    top = (1 - fx) * grid[np.ix_(y0, x0)] + fx * grid[np.ix_(y0, x1)]
    bottom = (1 - fx) * grid[np.ix_(y1, x0)] + fx * grid[np.ix_(y1, x1)]
    return (1 - fy) * top + fy * bottom


def _material_rng(material: Material) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(repr(material).encode("utf-8")))


def uv_unwrap(mesh: trimesh.Trimesh, material: Material) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The mesh to texture (vertices split at projection seams) and its (n_vertices, 2) UVs.

    Box projection scaled by ``material.texture_scale`` (see the module docstring); for
    "two-tone", height mapped to v in [0.25, 0.75] (the split at v = 0.5, away from the tile's
    wrapping edges) with u = 0.5, and the mesh returned unchanged. Faces keep their order.
    """
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if material.texture == "two-tone":
        z = vertices[:, 2]
        span = float(z.max() - z.min())
        height = (z - z.min()) / span if span > 0 else np.full(len(z), 0.5)
        return mesh, np.column_stack([np.full(len(z), 0.5), 0.25 + 0.5 * height])
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    face_axis = np.argmax(np.abs(np.cross(b - a, c - a)), axis=1)
    # One vertex per (original vertex, projection axis) pair that some face uses.
    keys, inverse = np.unique(faces * 3 + face_axis[:, None], return_inverse=True)
    source, axis = keys // 3, keys % 3
    split = trimesh.Trimesh(
        vertices[source],
        inverse.reshape(-1, 3),
        vertex_normals=np.asarray(mesh.vertex_normals)[source],
        process=False,
    )
    planes = np.array([[1, 2], [0, 2], [0, 1]])[axis]
    uv = np.take_along_axis(split.vertices, planes, axis=1) / material.texture_scale
    return split, uv


def textured_mesh(mesh: trimesh.Trimesh, material: Material, size: int = TEXTURE_SIZE) -> trimesh.Trimesh:
    """`uv_unwrap`'s mesh carrying the baked image, roughness and metallic as a glTF PBR
    material (``pyrender.Mesh.from_trimesh`` and glTF export read it as is)."""
    from PIL import Image  # lazy: only texturing needs it (a trimesh/scikit-image dependency)

    split, uv = uv_unwrap(mesh, material)
    pbr = trimesh.visual.material.PBRMaterial(
        baseColorFactor=(255, 255, 255, 255),
        baseColorTexture=Image.fromarray(bake(material, size)),
        roughnessFactor=material.roughness,
        metallicFactor=material.metallic,
    )
    split.visual = trimesh.visual.TextureVisuals(uv=uv, material=pbr)
    return split
