"""The room tabletop scenes are staged in: a textured floor and walls, random lights, a camera shell.

- The floor is a square slab whose top is 1 mm below z = 0 (objects rest on z = 0; the gap keeps
  their bases from tying with the floor in the depth buffer). Four walls stand at its edges, so
  that a camera low over the floor sees a wall, never the void, past it. Floor and walls are
  scene objects with instance id 0: they show in colour and depth but not in any mask.
- Lights: 1 to 4, each a point, spot or directional light at a random position on a hemisphere
  over the scene, with a colour temperature (2,700-7,500 K, converted to linear RGB) and power.
- The camera sits on a shell around the queried object: a distance in multiples of the object's
  diameter, an elevation above the floor, an azimuth that advances between the images of a scene.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from generators.rotations import rot_z
from generators.scene import Camera, Light, SceneObject, look_at, rigid

if TYPE_CHECKING:
    from assets.procedural.asset import Asset

FLOOR_GAP = 0.001  # the floor's top is this far below z = 0
LOOKS = 16  # distinct floor/wall textures per dataset seed: few enough that their meshes stay cached
_THICKNESS = 0.05
_SURFACES = ("wood", "fabric", "plastic", "glass")  # palettes the floor and walls draw from
_KINDS = ("point", "spot", "directional")


@lru_cache(maxsize=4 * LOOKS)
def _slab(kind: str, extents: tuple[float, float, float], index: int, seed: int) -> Asset:
    """A textured box (floor or wall) with its own material, cached per (extents, index, seed)."""
    from assets.procedural import primitives
    from assets.procedural.asset import Asset, Part, Symmetry
    from assets.procedural.materials import draw_material

    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index, len(kind))))
    palette = _SURFACES[int(rng.integers(len(_SURFACES)))]
    texture = ("checker", "stripes", "noise")[int(rng.integers(3))]
    material = draw_material(rng, palette, texture)
    scale = float(rng.uniform(0.1, 0.5)) * max(extents) / 4.0  # a pattern visible at room scale
    material = material.scaled(scale / material.texture_scale)
    part = Part(kind, primitives.box(extents), material)
    return Asset(kind, index, seed, (part,), Symmetry.none())


def room_size(needed: float) -> float:
    """The half-size of the room for a scene needing ``needed`` metres: the next power of two, so
    that rooms (and their cached, textured meshes) come in a few sizes."""
    return float(2.0 ** np.ceil(np.log2(max(needed, 1.0))))


def room(half_size: float, wall_height: float, look: int, seed: int) -> list[SceneObject]:
    """Floor and four walls around the origin; ``look`` (0 .. LOOKS-1) picks the textures."""
    t = _THICKNESS
    floor = _slab("floor", (2 * half_size, 2 * half_size, t), look, seed)
    objects = [SceneObject(floor, rigid(t=[0.0, 0.0, -FLOOR_GAP - t / 2]), 0)]
    wall = _slab("wall", (2 * half_size, t, wall_height), look, seed)
    for k in range(4):
        R = rot_z(k * np.pi / 2)
        centre = R @ np.array([0.0, half_size + t / 2, wall_height / 2 - FLOOR_GAP])
        objects.append(SceneObject(wall, rigid(R, centre), 0))
    return objects


def kelvin_to_rgb(kelvin: float) -> tuple[float, float, float]:
    """Linear RGB (max 1) of a black body at ``kelvin`` (Tanner Helland's fit of the Planckian locus
    in sRGB, 1,000-40,000 K, then linearised)."""
    t = kelvin / 100.0
    r = 255.0 if t <= 66 else 329.698727446 * (t - 60) ** -0.1332047592
    g = 99.4708025861 * np.log(t) - 161.1195681661 if t <= 66 else 288.1221695283 * (t - 60) ** -0.0755148492
    b = 255.0 if t >= 66 else (0.0 if t <= 19 else 138.5177312231 * np.log(t - 10) - 305.0447927307)
    srgb = np.clip(np.array([r, g, b]) / 255.0, 0.0, 1.0)
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    return tuple(float(v) for v in linear / linear.max())


def random_lights(
    rng: np.random.Generator, centre: np.ndarray, radius: float, count: tuple[int, int] = (1, 4)
) -> list[Light]:
    """``count`` lights of random kind on a hemisphere of ``radius`` over ``centre``. Powers are
    set so that a scene under one light is about as bright as under four (total ~ constant)."""
    n = int(rng.integers(count[0], count[1] + 1))
    lights = []
    for _ in range(n):
        kind = _KINDS[int(rng.integers(len(_KINDS)))]
        azimuth, elevation = rng.uniform(0, 2 * np.pi), rng.uniform(np.radians(30), np.radians(80))
        r = radius * rng.uniform(0.8, 1.2)
        position = centre + r * np.array(
            [np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)]
        )
        power = rng.uniform(0.6, 1.4) / np.sqrt(n)
        # pyrender's point and spot intensities fall off with the squared distance; directional not
        intensity = power * (3.0 if kind == "directional" else 3.0 * r**2)
        target = centre + rng.normal(0.0, 0.1 * radius, 3) * np.array([1.0, 1.0, 0.0])
        lights.append(
            Light(
                kind,
                position,
                target,
                kelvin_to_rgb(rng.uniform(2700, 7500)),
                float(intensity),
                spot_angle=float(rng.uniform(np.radians(25), np.radians(50))),
            )
        )
    return lights


def shell_camera(
    K: np.ndarray,
    width: int,
    height: int,
    target: np.ndarray,
    distance: float,
    elevation: float,
    azimuth: float,
    zfar: float,
) -> Camera:
    """A camera ``distance`` metres from ``target`` at ``elevation`` above the horizontal plane and
    ``azimuth`` about the world z axis, looking at ``target``."""
    eye = target + distance * np.array(
        [np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)]
    )
    return Camera(K, width, height, look_at(eye, target), znear=0.02, zfar=zfar)
