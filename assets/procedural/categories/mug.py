"""Mug: a lathed cup with a wall, a floor and a rounded lip, and a handle on the +y side.

Variation: height-to-radius ratio, straight / tapered / barrel / flared walls, wall and floor
thickness, foot bevel, handle style (ring-shaped torus arc or a swept curve from round to
square-ish, drooping up or down), handle reach and cross-section (round to ribbon-flat).
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (0.08, 0.12)  # height in metres
SIZE_AXIS = "z"
SYMMETRY = Symmetry.none()  # the handle breaks the rotational symmetry of the cup

_HEIGHT = 0.1  # nominal build height; the library rescales to SIZE_RANGE


def build(rng: np.random.Generator) -> list[Part]:
    h = _HEIGHT
    radius_top = h * rng.uniform(0.3, 0.55)
    wall_style = rng.choice(["straight", "tapered", "barrel", "flared"], p=[0.4, 0.3, 0.15, 0.15])
    taper = {
        "straight": 1.0,
        "tapered": rng.uniform(0.72, 0.9),
        "barrel": 1.0,
        "flared": rng.uniform(1.05, 1.15),
    }[wall_style]
    bulge = rng.uniform(0.08, 0.15) if wall_style == "barrel" else 0.0

    def radius(z: np.ndarray | float) -> np.ndarray:
        t = np.asarray(z) / h
        return radius_top * (taper + (1.0 - taper) * t + bulge * np.sin(np.pi * t))

    wall = radius_top * rng.uniform(0.05, 0.1)
    floor = h * rng.uniform(0.05, 0.12)
    bevel = min(wall * rng.uniform(0.5, 2.0), 0.3 * floor)
    body = P.lathe(_cup_profile(radius, h, wall, floor, bevel), segments=40)

    z_top, z_bottom = h * rng.uniform(0.72, 0.88), h * rng.uniform(0.14, 0.35)
    thickness = h * rng.uniform(0.028, 0.05)  # half-width of the handle along x
    flatness = rng.uniform(0.45, 1.0)  # radial / x half-width: 1 round, less a flat ribbon
    reach = h * rng.uniform(0.17, 0.35)

    def wall_at(z: float) -> float:  # the handle's ends sit inside the wall
        return float(radius(z)) - wall / 2.0

    if rng.uniform() < 0.35:
        handle = _ring_handle(wall_at, z_top, z_bottom, reach, thickness, flatness)
    else:
        handle = _swept_handle(rng, wall_at, z_top, z_bottom, reach, thickness, flatness)

    body_material = draw_material(rng, "ceramic")
    handle_material = body_material if rng.uniform() < 0.85 else draw_material(rng, "ceramic")
    return [Part("body", body, body_material), Part("handle", handle, handle_material)]


def _cup_profile(radius, h: float, wall: float, floor: float, bevel: float) -> np.ndarray:
    """(r, z) from the centre of the underside, up the outside, over the lip, down the inside."""
    z_out = np.linspace(bevel, h - wall / 2.0, 12)
    lip = np.linspace(0.0, np.pi, 7)[1:-1]
    r_lip = radius(h) - wall / 2.0
    z_in = np.linspace(h - wall / 2.0, floor + wall, 10)
    return np.concatenate(
        [
            [[0.0, 0.0], [radius(0.0) - bevel, 0.0]],
            np.stack([radius(z_out), z_out], 1),
            np.stack([r_lip + wall / 2.0 * np.cos(lip), h - wall / 2.0 + wall / 2.0 * np.sin(lip)], 1),
            np.stack([radius(z_in) - wall, z_in], 1),
            [[radius(floor) - wall - 0.4 * wall, floor], [0.0, floor]],
        ]
    )


def _ring_handle(wall_at, z_top, z_bottom, reach, thickness, flatness):
    """A torus arc through both attachment points whose far side is ``reach`` from the wall."""
    z_mid, half = (z_top + z_bottom) / 2.0, (z_top - z_bottom) / 2.0
    centre_out = (reach * reach - half * half) / (2.0 * reach)  # centre's distance from wall
    major = reach - centre_out
    arc = 2.0 * np.arctan2(half, -centre_out) + 0.15  # a little into the wall at both ends
    ring = P.torus(major, thickness * flatness, arc=arc, major_segments=32, minor_segments=12)
    ring = P.scale(ring, (1.0, 1.0, 1.0 / flatness))  # the torus axis becomes the x width
    ring = P.rotate(ring, -arc / 2.0, "z")  # symmetric about +x
    ring = P.rotate(ring, np.pi / 2.0, "x")  # arc plane xy -> xz
    ring = P.rotate(ring, np.pi / 2.0, "z")  # +x (outwards) -> +y
    return P.translate(ring, (0.0, wall_at(z_mid) + centre_out, z_mid))


def _swept_handle(rng, wall_at, z_top, z_bottom, reach, thickness, flatness):
    """A curve from the upper to the lower attachment; squareness and droop vary the shape."""
    t = np.linspace(0.0, 1.0, 24) ** rng.uniform(0.75, 1.35)
    squareness = rng.uniform(0.35, 1.0)  # exponent < 1 flattens the outer side
    z = z_top - (z_top - z_bottom) * (1.0 - np.cos(np.pi * t)) / 2.0
    y = np.array([wall_at(zi) for zi in z]) + reach * np.sin(np.pi * t) ** squareness
    a = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    section = np.stack([thickness * np.cos(a), thickness * flatness * np.sin(a)], 1)
    return P.sweep(np.stack([np.zeros_like(z), y, z], 1), section)
