"""Contact sheets of a category, for looking at what a builder makes.

A quick check for people writing builders, not the dataset renderer (that is the raster backend
in `generators`): flat base colours from the materials, one directional light, a 3/4 view from
the front-left and above.

    from assets.procedural.preview import contact_sheet, save_png
    save_png(contact_sheet("mug", n=16), "/tmp/mugs.png")
"""

from __future__ import annotations

import os

import numpy as np

from assets.procedural.asset import Asset
from assets.procedural.library import make_object

_FOV = np.radians(35.0)


def contact_sheet(category: str, n: int = 16, seed: int = 0, size: int = 128) -> np.ndarray:
    """(H, W, 3) uint8 grid of instances 0..n-1 of ``category``, ``size`` pixels per tile."""
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    import pyrender  # lazy: only previews need OpenGL

    columns = int(np.ceil(np.sqrt(n)))
    rows = int(np.ceil(n / columns))
    sheet = np.full((rows * size, columns * size, 3), 255, np.uint8)
    renderer = pyrender.OffscreenRenderer(size, size)
    try:
        for i in range(n):
            tile = _render(pyrender, renderer, make_object(category, i, seed, normalize=True))
            r, c = divmod(i, columns)
            sheet[r * size : (r + 1) * size, c * size : (c + 1) * size] = tile
    finally:
        renderer.delete()
    return sheet


def _render(pyrender, renderer, asset: Asset) -> np.ndarray:
    scene = pyrender.Scene(bg_color=(1.0, 1.0, 1.0, 1.0), ambient_light=(0.35, 0.35, 0.35))
    for part in asset.parts:
        m = part.material
        material = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=(*m.color, 1.0), metallicFactor=0.0, roughnessFactor=m.roughness
        )
        scene.add(pyrender.Mesh.from_trimesh(part.mesh, material=material, smooth=True))
    # Front-left, above: x forward, z up; the normalized asset fits in a sphere of radius 0.5.
    azimuth, elevation = np.radians(40.0), np.radians(30.0)
    direction = np.array(
        [np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)]
    )
    pose = _look_at(direction * 0.5 / np.sin(_FOV / 2.0) * 1.05)
    scene.add(pyrender.PerspectiveCamera(yfov=_FOV), pose=pose)
    scene.add(pyrender.DirectionalLight(color=np.ones(3), intensity=3.0), pose=pose)
    color, _ = renderer.render(scene)
    return color[..., :3]


def _look_at(eye: np.ndarray) -> np.ndarray:
    """Camera-to-world pose looking at the origin from ``eye`` (OpenGL: camera looks down -z)."""
    back = eye / np.linalg.norm(eye)
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    pose = np.eye(4)
    pose[:3, :3] = np.stack([right, up, back], 1)
    pose[:3, 3] = eye
    return pose


def save_png(image: np.ndarray, path: str) -> None:
    """Write an RGB uint8 image as PNG (through scikit-image's imageio, a pyrender dependency)."""
    import imageio.v3 as iio

    iio.imwrite(path, image)
