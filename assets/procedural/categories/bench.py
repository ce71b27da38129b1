"""Bench: a long seat along y (a sitter faces +x), supports at the ends, maybe a back and arms.

Variation: style (park bench with slatted seat and back on cast side frames, backless plank bench
on four legs, slab-ended bench, A-frame trestle bench, solid stone block bench); length, seat
depth and height, slat count and gaps, back height and recline, 2 or 3 side frames on long
benches, armrests or none, wood / metal / stone materials.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (1.0, 2.2)  # length along y in metres
SIZE_AXIS = "y"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["park", "legs", "slab", "trestle", "stone"], p=[0.35, 0.2, 0.15, 0.15, 0.15]))
    length = rng.uniform(1.2, 2.0)
    depth = rng.uniform(0.35, 0.55) if style != "legs" else rng.uniform(0.25, 0.45)
    seat_h = rng.uniform(0.4, 0.48)
    thick = rng.uniform(0.03, 0.06)
    wood = draw_material(rng, "wood")
    frame_mat = draw_material(rng, str(rng.choice(["metal", "wood", "plastic"], p=[0.6, 0.25, 0.15])))
    parts = []

    # Seat: slats along y or one plank / block.
    if style == "stone":
        thick = rng.uniform(0.08, 0.15)
    slatted = style in ("park", "trestle") or (style != "stone" and rng.uniform() < 0.35)
    if slatted:
        n = int(rng.integers(3, 7))
        gap = rng.uniform(0.01, 0.03)
        w = (depth - gap * (n - 1)) / n
        xs = -depth / 2 + w / 2 + np.arange(n) * (w + gap)
        seat = _boxes(np.stack([xs, np.zeros(n), np.full(n, seat_h - thick / 2)], 1), (w, length, thick))
    else:
        seat = P.translate(
            P.rounded_box((depth, length, thick), rng.uniform(0.003, 0.02), 2), (0, 0, seat_h - thick / 2)
        )
    seat_mat = wood
    if style == "stone":
        grey = float(rng.uniform(0.45, 0.75))
        seat_mat = Material((grey, grey * 0.97, grey * 0.92), roughness=0.9)
        frame_mat = seat_mat
    parts.append(Part("seat", seat, seat_mat))

    # Supports.
    top = seat_h - thick
    frames = 3 if style == "park" and length > 1.7 and rng.uniform() < 0.5 else 2
    inset = rng.uniform(0.05, 0.2) if style != "park" else rng.uniform(0.1, 0.2)
    ys = np.linspace(-length / 2 + inset, length / 2 - inset, frames)
    has_back = style == "park" or (style in ("slab", "legs") and rng.uniform() < 0.25)
    pieces = []
    if style == "legs":
        r = rng.uniform(0.02, 0.035)
        splay = rng.uniform(0.0, 0.08)
        starts, ends = [], []
        for y in ys:
            for s in (1, -1):
                starts.append((s * (depth / 2 - 0.05), y, top))
                ends.append((s * (depth / 2 - 0.05 + splay), y + np.sign(y) * splay, 0.0))
        pieces.append(_rods(starts, ends, r, 8 if rng.uniform() < 0.5 else 4))
        if rng.uniform() < 0.5:  # a long stretcher
            pieces.append(_rods([(0, ys[0], top * 0.3)], [(0, ys[-1], top * 0.3)], r * 0.7, 8))
    elif style in ("slab", "stone"):
        t = rng.uniform(0.04, 0.08) if style == "slab" else rng.uniform(0.15, 0.3)
        d = depth * (rng.uniform(0.8, 1.0) if style == "slab" else rng.uniform(0.7, 0.9))
        ys = np.linspace(-length / 2 + inset + t / 2, length / 2 - inset - t / 2, 2)
        pieces.append(_boxes([(0, y, top / 2) for y in ys], (d, t, top)))
    elif style == "trestle":
        r = rng.uniform(0.02, 0.035)
        starts, ends = [], []
        for y in ys:
            for s in (1, -1):
                starts.append((0, y, top))
                ends.append((s * depth * 0.55, y, 0.0))
        starts += [(0, ys[0], top * 0.4)]
        ends += [(0, ys[-1], top * 0.4)]
        pieces.append(_rods(starts, ends, r, 4))
    else:  # park: side frames with a leg at each end, carrying the back and the arm
        t = rng.uniform(0.025, 0.045)
        for y in ys:
            pieces.append(
                _boxes(
                    [(depth / 2 - 0.04, y, top / 2), (-depth / 2 + 0.04, y, top / 2), (0, y, top - 0.03)],
                    [(t * 1.5, t, top), (t * 1.5, t, top), (depth, t, 0.05)],
                )
            )
        if rng.uniform() < 0.4:  # curved cast feet
            for y in ys:
                pieces.append(P.translate(P.scale(P.sphere(1.0, 10), (depth * 0.55, t, 0.04)), (0, y, 0.02)))
    parts.append(Part("supports", P.merge(pieces), frame_mat))

    if has_back:
        back_h = rng.uniform(0.3, 0.5)
        recline = rng.uniform(0.1, 0.3)
        n = int(rng.integers(2, 5)) if slatted else 1
        gap = rng.uniform(0.02, 0.06)
        bh = (back_h - gap * (n - 1)) / n if n > 1 else back_h * rng.uniform(0.6, 1.0)
        zs = back_h - bh / 2 - np.arange(n) * (bh + gap)
        back = _boxes(np.stack([np.zeros(n), np.zeros(n), zs], 1), (thick * 0.8, length, bh))
        posts = _boxes(
            [(-thick * 0.4 - 0.012, y, back_h / 2 - 0.05) for y in ys], (0.025, 0.04, back_h + 0.1)
        )
        back = P.merge([back, posts])
        back = P.rotate(back, -recline, "y")
        back = P.translate(back, (-depth / 2 + 0.02, 0, seat_h + rng.uniform(0.02, 0.08)))
        parts.append(Part("back", back, seat_mat))
    if style in ("park", "slab") and rng.uniform() < 0.6:
        arm_h = rng.uniform(0.18, 0.26)
        arms = []
        for y in (ys[0], ys[-1]):
            arms.append(
                _boxes(
                    [(0, y, seat_h + arm_h), (depth / 2 - 0.06, y, seat_h + arm_h / 2)],
                    [(depth * 0.9, 0.05, 0.035), (0.035, 0.03, arm_h)],
                )
            )
        parts.append(Part("armrests", P.merge(arms), frame_mat))
    return parts


_UNIT_BOX = P.box((1.0, 1.0, 1.0))


def _boxes(centres, extents):
    """Many axis-aligned boxes as one mesh (vectorised; P.box per piece is slow for dozens)."""
    c = np.atleast_2d(np.asarray(centres, np.float64))
    e = np.broadcast_to(np.asarray(extents, np.float64), c.shape)
    verts = c[:, None] + e[:, None] * _UNIT_BOX.vertices[None]
    faces = _UNIT_BOX.faces[None] + len(_UNIT_BOX.vertices) * np.arange(len(c))[:, None, None]
    return P._mesh(verts.reshape(-1, 3), faces.reshape(-1, 3))


_UNIT: dict[int, object] = {}


def _unit_cylinder(segments: int):
    if segments not in _UNIT:  # radius 1 from z = 0 to z = 1, built once per segment count
        _UNIT[segments] = P.translate(P.cylinder(1.0, 1.0, segments), (0, 0, 0.5))
    return _UNIT[segments]


def _axle(centre, radius: float, width: float, segments: int = 12):
    """A cylinder along y centred on ``centre`` (hubs, chainrings, grips)."""
    c = np.asarray(centre, np.float64)
    return _rods([c - (0, width / 2, 0)], [c + (0, width / 2, 0)], radius, segments)


def _ring(centre, major: float, minor: float, nu: int = 32, nv: int = 8):
    """A closed torus in the xz plane (axis along y) around ``centre``; vectorised, no sweep."""
    u = np.linspace(0.0, 2.0 * np.pi, nu, endpoint=False)[:, None]
    v = np.linspace(0.0, 2.0 * np.pi, nv, endpoint=False)[None, :]
    rho = np.broadcast_to(major + minor * np.cos(v), (nu, nv))
    verts = np.stack([rho * np.cos(u), np.broadcast_to(minor * np.sin(v), rho.shape), rho * np.sin(u)], -1)
    idx = np.arange(nu * nv).reshape(nu, nv)
    a, b = idx, np.roll(idx, -1, 0)
    c, d = np.roll(b, -1, 1), np.roll(a, -1, 1)
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    verts = verts.reshape(-1, 3) + np.asarray(centre, np.float64)
    faces = P._outward(verts - np.asarray(centre, np.float64), faces)
    return P._mesh(verts, faces)


def _rod(a, b, radius: float, segments: int = 10):
    return _rods([a], [b], radius, segments)


def _rods(starts, ends, radius, segments: int = 10):
    """Many cylinders at once (one merged mesh): rod k runs from starts[k] to ends[k]."""
    a, b = np.atleast_2d(np.asarray(starts, np.float64)), np.atleast_2d(np.asarray(ends, np.float64))
    unit = _unit_cylinder(segments)
    d = b - a
    length = np.linalg.norm(d, axis=1, keepdims=True)
    w = d / length
    e = np.where(np.abs(w[:, :1]) > 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    u = np.cross(w, e)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(w, u)
    rad = np.broadcast_to(np.asarray(radius, np.float64), (len(a),))[:, None, None]
    x, y, z = unit.vertices.T
    verts = a[:, None] + rad * (x[None, :, None] * u[:, None] + y[None, :, None] * v[:, None])
    verts = verts + z[None, :, None] * length[:, :, None] * w[:, None]
    faces = unit.faces[None] + len(unit.vertices) * np.arange(len(a))[:, None, None]
    return P._mesh(verts.reshape(-1, 3), faces.reshape(-1, 3))
