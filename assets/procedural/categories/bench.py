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
        seat = P.boxes(np.stack([xs, np.zeros(n), np.full(n, seat_h - thick / 2)], 1), (w, length, thick))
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
        pieces.append(P.rods(starts, ends, r, 8 if rng.uniform() < 0.5 else 4))
        if rng.uniform() < 0.5:  # a long stretcher
            pieces.append(P.rods([(0, ys[0], top * 0.3)], [(0, ys[-1], top * 0.3)], r * 0.7, 8))
    elif style in ("slab", "stone"):
        t = rng.uniform(0.04, 0.08) if style == "slab" else rng.uniform(0.15, 0.3)
        d = depth * (rng.uniform(0.8, 1.0) if style == "slab" else rng.uniform(0.7, 0.9))
        ys = np.linspace(-length / 2 + inset + t / 2, length / 2 - inset - t / 2, 2)
        pieces.append(P.boxes([(0, y, top / 2) for y in ys], (d, t, top)))
    elif style == "trestle":
        r = rng.uniform(0.02, 0.035)
        starts, ends = [], []
        for y in ys:
            for s in (1, -1):
                starts.append((0, y, top))
                ends.append((s * depth * 0.55, y, 0.0))
        starts += [(0, ys[0], top * 0.4)]
        ends += [(0, ys[-1], top * 0.4)]
        pieces.append(P.rods(starts, ends, r, 4))
    else:  # park: side frames with a leg at each end, carrying the back and the arm
        t = rng.uniform(0.025, 0.045)
        for y in ys:
            pieces.append(
                P.boxes(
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
        back = P.boxes(np.stack([np.zeros(n), np.zeros(n), zs], 1), (thick * 0.8, length, bh))
        posts = P.boxes(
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
                P.boxes(
                    [(0, y, seat_h + arm_h), (depth / 2 - 0.06, y, seat_h + arm_h / 2)],
                    [(depth * 0.9, 0.05, 0.035), (0.035, 0.03, arm_h)],
                )
            )
        parts.append(Part("armrests", P.merge(arms), frame_mat))
    return parts
