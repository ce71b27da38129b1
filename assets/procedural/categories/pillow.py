"""Pillow: a soft cushion lying flat, puffed in the middle and pinched at the seams.

Variation: shape (rectangular bed pillow, square cushion, round cushion, cylindrical bolster),
size and loft, corner "ears", how much the sides draw in, an optional piped seam, optional
button tufting, one or two fabrics. The symmetry tag is measured on the built shape (a square
cushion: order 4 about z; rectangular: order 2; round: continuous z; a bolster: continuous
about its long x axis).
"""

from __future__ import annotations

import numpy as np
import trimesh

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry, rotational_symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (0.3, 0.75)  # largest extent in metres
SIZE_AXIS = "max"

_N = 16  # grid points per side of a cushion surface
_SEG = 32  # angular samples of round shapes


def SYMMETRY(parts: list[Part]) -> Symmetry:  # the library reads this name
    if parts[0].name == "bolster":
        return Symmetry.continuous("x")
    return rotational_symmetry(parts, _SEG)


def build(rng: np.random.Generator) -> list[Part]:
    shape = str(rng.choice(["bed", "square", "round", "bolster"], p=[0.35, 0.35, 0.15, 0.15]))
    fabric = draw_material(rng, "fabric")
    if shape == "bolster":
        return _bolster(rng, fabric)
    if shape == "round":
        a = b = rng.uniform(0.18, 0.25)
    elif shape == "square":
        a = b = rng.uniform(0.2, 0.3)
    else:
        a, b = rng.uniform(0.3, 0.38), rng.uniform(0.18, 0.25)
    loft = min(a, b) * rng.uniform(0.3, 0.55)  # half thickness at the centre
    power = rng.uniform(1.8, 3.5)  # flatter top as it grows
    pinch = rng.uniform(0.2, 0.5)

    if shape == "round":
        r = np.linspace(0.0, 1.0, _N)
        th = np.linspace(0.0, 2.0 * np.pi, _SEG, endpoint=False)
        rr, tt = np.meshgrid(r, th, indexing="ij")
        x, y = a * rr * np.cos(tt), a * rr * np.sin(tt)
        h = loft * (1.0 - rr**power) ** pinch
        body = _closed_surface(x, y, h, wrap=True)
        rim = np.stack([a * np.cos(th), a * np.sin(th), np.zeros_like(th)], 1)
    else:
        u = np.linspace(-1.0, 1.0, _N)
        uu, vv = np.meshgrid(u, u, indexing="ij")
        draw = rng.uniform(0.0, 0.07)  # sides draw in between the corners
        x = a * uu * (1.0 - draw * (1.0 - vv**2))
        y = b * vv * (1.0 - draw * (1.0 - uu**2))
        h = loft * ((1.0 - np.abs(uu) ** power) * (1.0 - np.abs(vv) ** power)) ** pinch
        body = _closed_surface(x, y, h, wrap=False)
        rim = np.concatenate(
            [
                np.stack([x[:, 0], y[:, 0]], 1),
                np.stack([x[-1, :], y[-1, :]], 1)[1:],
                np.stack([x[::-1, -1], y[::-1, -1]], 1)[1:],
                np.stack([x[0, ::-1], y[0, ::-1]], 1)[1:-1],
            ]
        )
        rim = np.column_stack([rim, np.zeros(len(rim))])
    parts = [Part("cushion", body, fabric)]
    if rng.uniform() < 0.35:
        parts.append(
            Part(
                "piping",
                P.sweep(rim, loft * rng.uniform(0.06, 0.12), 8, closed=True),
                draw_material(rng, "fabric") if rng.uniform() < 0.5 else fabric,
            )
        )
    if rng.uniform() < 0.3:
        if shape == "round" or rng.uniform() < 0.5:
            spots = np.zeros((1, 2))
        else:
            g = np.array([-0.4, 0.4])
            spots = np.stack(np.meshgrid(g * a, g * b), -1).reshape(-1, 2)
        buttons = []
        for sx, sy in spots:
            for sz in (1.0, -1.0):
                z = sz * loft * ((1 - abs(sx / a) ** power) * (1 - abs(sy / b) ** power)) ** pinch * 0.93
                buttons.append(
                    P.translate(
                        P.scale(P.sphere(1.0, 12), (loft * 0.12, loft * 0.12, loft * 0.06)), (sx, sy, z)
                    )
                )
        parts.append(Part("buttons", P.merge(buttons), draw_material(rng, "fabric")))
    return parts


def _closed_surface(x: np.ndarray, y: np.ndarray, h: np.ndarray, wrap: bool) -> trimesh.Trimesh:
    """Top (z = h) and bottom (z = -h) sheets over an (I, J) grid, sharing the rim where h = 0;
    ``wrap`` joins the last column to the first (a polar grid)."""
    rows, cols = x.shape
    top = np.stack([x, y, h], -1).reshape(-1, 3)
    bottom = np.stack([x, y, -h], -1).reshape(-1, 3)
    idx = np.arange(rows * cols).reshape(rows, cols)
    right = np.roll(idx, -1, 1) if wrap else idx[:, 1:]
    left = idx if wrap else idx[:, :-1]
    a, b, c, d = left[:-1], left[1:], right[1:], right[:-1]
    quads = np.stack([a, b, c, d], -1).reshape(-1, 4)
    tri = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    faces = np.concatenate([tri, tri[:, ::-1] + rows * cols])
    vertices = np.concatenate([top, bottom])
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    # Orient outwards: the top sheet's normals point up.
    n = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    if n[: len(tri), 2].sum() < 0:
        mesh = trimesh.Trimesh(vertices, faces[:, ::-1], process=False)
    return mesh


def _bolster(rng, fabric) -> list[Part]:
    length = rng.uniform(0.45, 0.75)
    r = length * rng.uniform(0.12, 0.22)
    end = r * rng.uniform(0.3, 0.9)  # how far the ends round off
    t = np.linspace(0.0, np.pi / 2.0, 8)
    cap = np.stack([r * np.cos(t), length / 2.0 - end + end * np.sin(t)], 1)  # (radius, z)
    cap[-1, 0] = 0.0
    prof = np.vstack([cap[::-1] * [1, -1], cap[1:]])
    prof[0, 0] = 0.0
    body = P.rotate(P.lathe(prof, _SEG, crease=np.pi), np.pi / 2.0, "y")  # axis z -> x
    parts = [Part("bolster", body, fabric)]
    if rng.uniform() < 0.6:  # piped rings at the ends
        rings = [
            P.translate(
                P.rotate(P.torus(r * 0.98, r * 0.05, major_segments=_SEG, minor_segments=8), np.pi / 2, "y"),
                (s * (length / 2.0 - end), 0, 0),
            )
            for s in (1.0, -1.0)
        ]
        parts.append(
            Part("piping", P.merge(rings), draw_material(rng, "fabric") if rng.uniform() < 0.5 else fabric)
        )
    return parts
