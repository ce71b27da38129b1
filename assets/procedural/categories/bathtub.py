"""Bathtub: an open basin (long axis x), a faucet at the -x end, maybe feet or an apron.

Variation: style (built-in rectangular tub with a wide deck and a front apron, freestanding oval
tub on a plinth, clawfoot roll-top tub on four feet, slipper tub with a raised back); length,
width, depth, basin rounding, wall thickness, foot style, faucet (deck spout, wall spout, tall
floor-standing mixer).
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (1.4, 1.9)  # length in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["builtin", "oval", "clawfoot", "slipper"], p=[0.35, 0.25, 0.25, 0.15]))
    L = rng.uniform(1.5, 1.8)
    W = rng.uniform(0.68, 0.85)
    H = rng.uniform(0.5, 0.65)
    enamel = Material(
        tuple(float(c) for c in np.clip(rng.uniform(0.88, 1.0) * np.array([1.0, 0.99, 0.96]), 0, 1)),
        roughness=0.15,
    )
    parts = []
    lift = 0.0
    if style == "builtin":
        wall = rng.uniform(0.06, 0.12)
        radius = rng.uniform(0.1, 0.3)
        outer = P.rounded_rectangle(L, W, 0.01, 2)
        inner = P.rounded_rectangle(L - 2 * wall, W - 2 * wall, radius, 4)
        shell = P.translate(P.extrude(outer, 0.06, holes=[inner]), (0, 0, H - 0.03))
        depth = H * rng.uniform(0.7, 0.85)
        basin = P.lathe(_basin_profile(1.0, depth, 0.02), segments=32)
        basin = P.translate(P.scale(basin, ((L - 2 * wall) / 2, (W - 2 * wall) / 2, 1.0)), (0, 0, H - depth))
        apron = P.translate(P.box((L, W, H - 0.06)), (0, 0, (H - 0.06) / 2))
        parts.append(Part("tub", P.merge([shell, basin]), enamel))
        panel = enamel if rng.uniform() < 0.6 else draw_material(rng, str(rng.choice(["wood", "ceramic"])))
        parts.append(Part("apron", apron, panel))
        faucet_x, deck_z = -L / 2 + wall / 2, H
    else:
        lift = rng.uniform(0.1, 0.2) if style == "clawfoot" else rng.uniform(0.0, 0.06)
        depth = H - lift
        rim = rng.uniform(0.02, 0.04)
        basin = P.lathe(_basin_profile(1.0, depth, rim / (W / 2), rolled=style == "clawfoot"), segments=40)
        basin = P.scale(basin, (L / 2, W / 2, 1.0))
        if style == "slipper":  # the back end rises
            v = basin.vertices.copy()
            t = np.clip(-v[:, 0] / (L / 2), 0.0, 1.0) ** 2 * np.clip(v[:, 2] / depth, 0.0, 1.0)
            v[:, 2] += t * rng.uniform(0.12, 0.25)
            basin = P._mesh(v, basin.faces)
        parts.append(Part("tub", P.translate(basin, (0, 0, lift)), enamel))
        feet_mat = draw_material(rng, "metal")
        if style == "clawfoot":
            feet = []
            for sx in (1, -1):
                for sy in (1, -1):
                    c = (sx * L * 0.33, sy * W * 0.3, lift * 0.55)
                    feet.append(P.translate(P.frustum(0.03, 0.05, lift * 1.1, 10), c))
                    feet.append(P.translate(P.sphere(0.045, 10), (c[0], c[1], 0.04)))
            parts.append(Part("feet", P.merge(feet), feet_mat))
        elif lift > 0.02:
            plinth = P.scale(P.cylinder(1.0, lift + 0.05, 32), (L * 0.35, W * 0.3, 1.0))
            parts.append(Part("plinth", P.translate(plinth, (0, 0, (lift + 0.05) / 2)), enamel))
        faucet_x, deck_z = -L / 2 - 0.02, lift + depth

    # Faucet: on the deck, on the wall behind (-x), or a tall floor-standing mixer.
    kind = (
        str(rng.choice(["deck", "wall", "floor"]))
        if style != "builtin"
        else str(rng.choice(["deck", "wall"]))
    )
    reach = rng.uniform(0.12, 0.22)
    if kind == "deck":
        up = rng.uniform(0.12, 0.25)
        base = (faucet_x + 0.04, 0.0, deck_z)
    elif kind == "wall":
        up = 0.0
        base = (faucet_x - 0.05, 0.0, deck_z + rng.uniform(0.12, 0.25))
    else:
        up = deck_z + rng.uniform(0.2, 0.35)
        base = (faucet_x - 0.12, 0.0, 0.0)
    a = np.linspace(0.0, np.pi / 2, 8)
    bend = rng.uniform(0.05, 0.08)
    path = [np.add(base, (0, 0, 0))] if up > 0 else []
    corner = np.add(base, (0, 0, up))
    path += [corner + (bend * (1 - np.cos(t)) * 1.0, 0, bend * np.sin(t)) for t in a]
    path.append(path[-1] + (reach + (0.12 if kind == "floor" else 0.0), 0, 0))
    path.append(path[-1] + (0.02, 0, -0.05))
    spout = P.sweep(np.asarray(path), rng.uniform(0.012, 0.02), 10)
    handles = [
        P.translate(P.cylinder(0.02, 0.04, 10), np.add(base, (0.0, s * 0.08, up * 0.6 + 0.02)))
        for s in (1, -1)
    ]
    parts.append(Part("faucet", P.merge([spout, *handles]), draw_material(rng, "metal")))
    return parts


def _basin_profile(r: float, depth: float, wall: float, rolled: bool = False) -> np.ndarray:
    """(r, z) of an open basin of radius ``r`` from the underside centre, over the rim, to the floor."""
    t = np.linspace(0.0, np.pi / 2, 7)
    round_r = 0.3 * r
    outside = [(0.0, 0.0)] + [(r - round_r + round_r * np.sin(a), round_r * (1 - np.cos(a))) for a in t]
    outside.append((r, depth - wall))
    lip = [(r + wall * 0.6 * rolled, depth - wall * 0.2), (r, depth), (r - wall, depth)]
    rin = r - wall
    inside = [(rin, round_r)] + [
        (rin - round_r + round_r * np.cos(a), wall + round_r * (1 - np.sin(a))) for a in t
    ]
    inside.append((0.0, wall))
    return np.asarray(outside + lip + inside)
