"""Loudspeaker: a cabinet with cone drivers on the front (+x), or a cylindrical smart speaker.

Variation: style (bookshelf box with a tweeter and a woofer; floor-standing tower with 2-3
woofers on a plinth; trapezoidal PA cabinet with a grille and a top handle; cylindrical
speaker with a fabric wrap and a top cap), cabinet proportions and corner rounding, driver
count and sizes, bass port or none, veneer / painted / plastic finish.
"""

from __future__ import annotations

import numpy as np
import trimesh

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.2, 1.2)  # height in metres (bookshelf or smart speaker to tower)
SIZE_AXIS = "z"

_SEG = 32
_CONE = Material((0.06, 0.06, 0.065), roughness=0.7)


def SYMMETRY(parts: list[Part]) -> Symmetry:  # the library reads this name
    return Symmetry.none() if any(p.name == "drivers" for p in parts) else Symmetry.continuous("z")


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["bookshelf", "tower", "pa", "cylinder"], p=[0.35, 0.3, 0.15, 0.2]))
    if style == "cylinder":
        return _cylinder(rng)
    if style == "pa":
        return _pa(rng)
    tower = style == "tower"
    h = rng.uniform(0.85, 1.15) if tower else rng.uniform(0.25, 0.4)
    w = rng.uniform(0.17, 0.26) if tower else h * rng.uniform(0.55, 0.75)
    d = w * rng.uniform(1.0, 1.6)
    z0 = rng.uniform(0.03, 0.06) if tower else 0.0
    cabinet = draw_material(rng, str(rng.choice(["wood", "plastic", "car_paint"], p=[0.45, 0.35, 0.2])))
    body = [
        P.translate(P.rounded_box((d, w, h - z0), rng.uniform(0.003, 0.03), 2), (0, 0, z0 + (h - z0) / 2))
    ]
    parts = []
    if tower:
        plinth = P.translate(P.rounded_box((d * 1.15, w * 1.25, z0), 0.005, 1), (0, 0, z0 / 2))
        parts.append(Part("plinth", plinth, draw_material(rng, "metal")))
    x_front = d / 2.0
    woofer_r = w * rng.uniform(0.32, 0.42)
    tweeter_r = w * rng.uniform(0.1, 0.15)
    drivers, frames = [], []
    z_tweet = h - w * 0.35
    drivers.append(_driver(tweeter_r, (x_front, 0, z_tweet)))
    frames.append(_frame(tweeter_r, (x_front, 0, z_tweet)))
    count = int(rng.integers(2, 4)) if tower else 1
    z = z_tweet - tweeter_r - woofer_r * 1.25
    for _ in range(count):
        drivers.append(_driver(woofer_r, (x_front, 0, z)))
        frames.append(_frame(woofer_r, (x_front, 0, z)))
        z -= woofer_r * 2.3
    if rng.uniform() < 0.5 and z - z0 > woofer_r * 0.4:
        port_r = woofer_r * 0.3
        drivers.append(
            P.translate(
                P.rotate(P.cylinder(port_r, 0.02, 20, port_r * 0.8), np.pi / 2, "y"),
                (x_front, 0, max(z + woofer_r * 0.6, z0 + port_r * 1.5)),
            )
        )
    parts += [
        Part("cabinet", P.merge(body), cabinet),
        Part("drivers", P.merge(drivers), _CONE),
        Part("driver_rims", P.merge(frames), draw_material(rng, "metal") if rng.uniform() < 0.5 else _CONE),
    ]
    return parts


def _driver(r: float, at) -> trimesh.Trimesh:
    """A cone with a surround and a dust cap, facing +x, its rim on the plane x = at[0]."""
    prof = [
        (0.0, -0.5 * r),
        (1.0 * r, -0.5 * r),
        (1.0 * r, 0.01 * r),
        (0.92 * r, 0.06 * r),
        (0.84 * r, 0.01 * r),
        (0.3 * r, -0.25 * r),
        (0.26 * r, -0.16 * r),
        (0.14 * r, -0.1 * r),
        (0.0, -0.09 * r),
    ]
    return P.translate(P.rotate(P.lathe(prof, 24), np.pi / 2, "y"), at)


def _frame(r: float, at) -> trimesh.Trimesh:
    ring = P.torus(r * 1.04, r * 0.06, major_segments=24, minor_segments=6)
    return P.translate(P.rotate(ring, np.pi / 2, "y"), at)


def _pa(rng) -> list[Part]:
    h = rng.uniform(0.5, 0.8)
    w_front = h * rng.uniform(0.55, 0.7)
    w_back = w_front * rng.uniform(0.5, 0.75)
    d = h * rng.uniform(0.45, 0.6)
    outline = [(d / 2, w_front / 2), (-d / 2, w_back / 2), (-d / 2, -w_back / 2), (d / 2, -w_front / 2)]
    box = P.translate(P.extrude(outline, h), (0, 0, h / 2))
    grille = P.translate(P.box((0.01, w_front * 0.92, h * 0.92)), (d / 2 + 0.004, 0, h / 2))
    woofer_r = w_front * 0.36
    drivers = [
        _driver(woofer_r, (d / 2 + 0.012, 0, h * 0.38)),
        P.translate(P.box((0.02, w_front * 0.5, h * 0.14)), (d / 2 + 0.01, 0, h * 0.8)),
    ]  # horn
    handle = P.sweep(
        np.concatenate(
            [
                [(-d * 0.15, -0.06, h - 0.01)],
                [(-d * 0.15, -0.05, h + 0.03)],
                [(-d * 0.15, 0.05, h + 0.03)],
                [(-d * 0.15, 0.06, h - 0.01)],
            ]
        ),
        0.012,
        8,
    )
    black = Material((0.08, 0.08, 0.08), roughness=0.8)
    return [
        Part("cabinet", box, black if rng.uniform() < 0.7 else draw_material(rng, "plastic")),
        Part("grille", grille, draw_material(rng, "metal", "solid")),
        Part("drivers", P.merge(drivers), _CONE),
        Part("handle", handle, black),
    ]


def _cylinder(rng) -> list[Part]:
    h = rng.uniform(0.15, 0.3)
    r = h * rng.uniform(0.25, 0.5)
    round_top = rng.uniform() * 0.5 * r
    t = np.linspace(0.0, np.pi / 2, 6)
    prof = (
        [(0.0, 0.0), (r * 0.95, 0.0), (r, 0.01)]
        + [(r - round_top + round_top * np.cos(a), h - round_top + round_top * np.sin(a)) for a in t]
        + [(0.0, h)]
    )
    body = P.lathe(prof, _SEG)
    cap_r = r * rng.uniform(0.6, 0.95)
    cap = P.translate(P.cylinder(cap_r, 0.006, _SEG), (0, 0, h + 0.002))
    ring = P.translate(P.torus(cap_r * 0.8, 0.003, major_segments=_SEG, minor_segments=6), (0, 0, h + 0.005))
    return [
        Part("body", body, draw_material(rng, "fabric")),
        Part("top", cap, draw_material(rng, "plastic")),
        Part("light_ring", ring, Material((0.3, 0.7, 1.0), roughness=0.2)),
    ]
