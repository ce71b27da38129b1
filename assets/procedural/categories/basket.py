"""Basket: an open woven container (round, square or oblong, straight or flared), a rim, handles.

Variation: plan shape (round, square, oblong), height-to-width ratio from a flat tray to a tall
hamper, flare of the walls, wall thickness, a rolled rim or none, an arched handle over the top,
two side handles or none, wicker (stripes / noise), wood or plastic finish.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (0.2, 0.5)  # largest extent in metres
SIZE_AXIS = "max"


def SYMMETRY(parts: list[Part]) -> Symmetry:  # noqa: N802 - the contract's name
    """Round without handles: continuous; square without handles: 4-fold; otherwise 2-fold."""
    names = {p.name for p in parts}
    handled = bool(names & {"handle", "side_handles"})
    if "round_body" in names:
        return Symmetry.discrete("z", 2) if handled else Symmetry.continuous("z")
    if "square_body" in names and not handled:
        return Symmetry.discrete("z", 4)
    return Symmetry.discrete("z", 2)


def build(rng: np.random.Generator) -> list[Part]:
    shape = str(rng.choice(["round", "square", "oblong"], p=[0.45, 0.25, 0.3]))
    w = 0.35
    h = w * rng.uniform(0.25, 1.0)
    flare = rng.uniform(1.0, 1.35)  # top / bottom width
    wall = w * rng.uniform(0.015, 0.035)
    aspect = rng.uniform(1.3, 1.8) if shape == "oblong" else 1.0  # x / y
    half_x, half_y = w / 2 * aspect, w / 2  # at the top

    if shape == "round":
        r1, r0 = half_y, half_y / flare
        profile = [(0.0, 0.0), (r0, 0.0), (r1, h), (r1 - wall, h), (r0 - wall, wall), (0.0, wall)]
        body = P.lathe(profile, segments=32)
        body = P.scale(body, (aspect, 1.0, 1.0))
        rim_path = None
    else:
        radius = w * rng.uniform(0.02, 0.15)
        outer = P.rounded_rectangle(2 * half_x, 2 * half_y, radius, 3)
        inner = P.rounded_rectangle(
            2 * half_x - 2 * wall, 2 * half_y - 2 * wall, max(radius - wall, 0.001), 3
        )
        walls = P.translate(P.extrude(outer, h, holes=[inner]), (0, 0, h / 2))
        floor = P.translate(P.extrude(inner, wall), (0, 0, wall / 2))
        body = P.merge([walls, floor])
        v = body.vertices.copy()  # taper towards the bottom
        f = 1.0 / flare + (1.0 - 1.0 / flare) * v[:, 2:3] / h
        v[:, :2] *= f
        body = P._mesh(v, body.faces)
        rim_path = np.column_stack([outer - np.sign(outer) * wall / 2, np.full(len(outer), h)])
    weave = draw_material(rng, "wood", texture=str(rng.choice(["stripes", "noise", "checker"])))
    if rng.uniform() < 0.2:
        weave = draw_material(rng, "plastic")
    parts = [Part(f"{shape if shape != 'oblong' else 'rect'}_body", body, weave)]

    if rng.uniform() < 0.6:  # a rolled rim
        t = wall * rng.uniform(0.8, 1.6)
        if rim_path is None:
            ring = P.scale(
                P.torus(half_y - wall / 2, t, major_segments=32, minor_segments=8), (aspect, 1.0, 1.0)
            )
            rim = P.translate(ring, (0, 0, h))
        else:
            rim = P.sweep(rim_path, t, 8, closed=True)
        parts.append(Part("rim", rim, weave if rng.uniform() < 0.6 else draw_material(rng, "wood")))

    handle = str(rng.choice(["arch", "side", "none"], p=[0.4, 0.35, 0.25]))
    if handle == "arch":  # an arch over the top along y, ends inside the side walls
        rise = w * rng.uniform(0.35, 0.8)
        a = np.linspace(0.0, np.pi, 20)
        path = np.stack([np.zeros_like(a), (half_y - wall) * np.cos(a), h - 0.04 * w + rise * np.sin(a)], 1)
        section = P.rounded_rectangle(w * rng.uniform(0.02, 0.05), w * rng.uniform(0.012, 0.025), 0.003, 2)
        parts.append(Part("handle", P.sweep(path, section), draw_material(rng, "wood")))
    elif handle == "side":  # two loops on the ends of the long axis
        loop_r = w * rng.uniform(0.06, 0.1)
        loop = P.torus(loop_r, wall * 0.9, arc=np.pi, major_segments=12, minor_segments=6)
        loop = P.rotate(P.rotate(loop, -np.pi / 2, "z"), np.pi / 2, "y")  # a half ring bulging towards +x
        loops = [
            P.translate(P.rotate(loop, ang, "z"), (s * (half_x + wall * 0.2), 0, h * 0.85))
            for s, ang in ((1, 0.0), (-1, np.pi))
        ]
        parts.append(Part("side_handles", P.merge(loops), weave))
    return parts
