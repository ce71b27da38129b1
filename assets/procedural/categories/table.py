"""Table: a top on legs, a pedestal or trestles; dining, coffee and side tables.

Variation: kind (dining, low coffee table, small side table) sets height and top size; top
shape (round, oval, square, rectangular) with thickness and corner rounding; support (3 or 4
round / square / tapered legs, straight or splayed, with or without apron and stretchers; a
pedestal column on a disc or a four-footed cross; two trestle ends joined by a beam); an
optional lower shelf; wood, metal or glass top on a wood or metal frame. The symmetry tag is
measured on the built shape (round on a pedestal: continuous; square on 4 legs: order 4;
rectangular: order 2).
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry, rotational_symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (0.5, 2.0)  # largest extent (usually the top's length) in metres
SIZE_AXIS = "max"

_SEGMENTS = 32  # every round piece uses it, so a round table is invariant under 2*pi/32


def SYMMETRY(parts: list[Part]) -> Symmetry:  # the library reads this name
    return rotational_symmetry(parts, _SEGMENTS)


def build(rng: np.random.Generator) -> list[Part]:
    kind = str(rng.choice(["dining", "coffee", "side"], p=[0.5, 0.3, 0.2]))
    if kind == "dining":
        height = rng.uniform(0.71, 0.78)
        shape = str(rng.choice(["round", "oval", "square", "rect"], p=[0.25, 0.1, 0.15, 0.5]))
        length = rng.uniform(0.9, 1.3) if shape in ("round", "square") else rng.uniform(1.3, 2.0)
    elif kind == "coffee":
        height = rng.uniform(0.36, 0.5)
        shape = str(rng.choice(["round", "oval", "square", "rect"], p=[0.25, 0.15, 0.2, 0.4]))
        length = rng.uniform(0.6, 0.9) if shape in ("round", "square") else rng.uniform(0.9, 1.4)
    else:
        height = rng.uniform(0.5, 0.7)
        shape = str(rng.choice(["round", "square"]))
        length = rng.uniform(0.4, 0.6)
    width = length if shape in ("round", "square") else length * rng.uniform(0.45, 0.65)
    thick = rng.uniform(0.02, 0.06)

    top_mat = draw_material(
        rng, str(rng.choice(["wood", "glass", "metal", "plastic"], p=[0.6, 0.15, 0.1, 0.15]))
    )
    frame = draw_material(rng, str(rng.choice(["wood", "metal"], p=[0.6, 0.4])))

    if shape in ("round", "oval"):
        top = P.scale(P.cylinder(length / 2.0, thick, _SEGMENTS), (1.0, width / length, 1.0))
    else:
        corner = rng.uniform(0.002, 0.06) if rng.uniform() < 0.7 else min(length, width) * 0.2
        top = P.rounded_box((length, width, thick), corner, 3)
    parts = [Part("top", P.translate(top, (0, 0, height - thick / 2.0)), top_mat)]

    round_top = shape in ("round", "oval")
    options = ["legs", "pedestal"] + (["trestle"] if shape == "rect" and kind != "side" else [])
    probs = {"legs": 0.6, "pedestal": 0.25 if round_top or kind == "side" else 0.12, "trestle": 0.2}
    p = np.array([probs[o] for o in options])
    support = str(rng.choice(options, p=p / p.sum()))
    under = height - thick
    if support == "legs":
        parts += _legs(rng, under, length, width, round_top, kind, frame)
    elif support == "pedestal":
        parts.append(Part("pedestal", _pedestal(rng, under, min(length, width)), frame))
    else:
        parts.append(Part("trestles", _trestles(rng, under, length, width), frame))
    return parts


def _legs(rng, top: float, length: float, width: float, round_top: bool, kind: str, frame):
    count = 3 if round_top and rng.uniform() < 0.3 else 4
    inset = rng.uniform(0.04, 0.12) * min(length, width)
    r = rng.uniform(0.015, 0.035) * (1.3 if kind == "dining" else 1.0)
    if count == 4 and not round_top:
        corners = np.array(
            [
                (sx * (length / 2.0 - inset), sy * (width / 2.0 - inset))
                for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))
            ]
        )
    else:
        a = (
            np.pi / count + 2.0 * np.pi * np.arange(count) / count
            if count == 4
            else 2.0 * np.pi * np.arange(count) / count
        )
        corners = np.stack([(length / 2.0 - inset) * np.cos(a), (width / 2.0 - inset) * np.sin(a)], 1)
    splay = rng.uniform(0.05, 0.15) if rng.uniform() < 0.3 else 0.0
    style = str(rng.choice(["round", "square", "tapered"]))
    feet = corners + splay * top * corners / np.linalg.norm(corners, axis=1, keepdims=True)
    pieces = []
    for (x, y), (fx, fy) in zip(corners, feet, strict=True):
        a, b = np.array([x, y, top]), np.array([fx, fy, 0.0])
        axis = a - b
        n = float(np.linalg.norm(axis))
        if style == "round":
            leg = P.cylinder(r, n, 12)
        elif style == "square":
            leg = P.box((2 * r, 2 * r, n))
        else:
            leg = P.frustum(r * 0.5, r * 1.2, n, 12)
        pieces.append(P.translate(P.align(leg, axis), (a + b) / 2.0))
    out = []
    if rng.uniform() < 0.5 and splay == 0.0:  # apron: a frame under the top joining the legs
        depth = rng.uniform(0.05, 0.11)
        ring = np.vstack([corners, corners[:1]])
        for p, q in zip(ring[:-1], ring[1:], strict=True):
            mid, d = (p + q) / 2.0, q - p
            rail = P.box((float(np.linalg.norm(d)), r * 0.8, depth))
            pieces.append(
                P.translate(P.rotate(rail, float(np.arctan2(d[1], d[0])), "z"), (*mid, top - depth / 2.0))
            )
    shelf = kind == "coffee" and rng.uniform() < 0.45 and splay == 0.0
    if shelf:
        z = top * rng.uniform(0.15, 0.3)
        sx, sy = np.abs(corners).max(0)
        board = (
            P.box((2 * sx + 2 * r, 2 * sy + 2 * r, 0.02))
            if not round_top
            else P.scale(P.cylinder(1.0, 0.02, _SEGMENTS), (sx + r, sy + r, 1.0))
        )
        out.append(Part("shelf", P.translate(board, (0, 0, z)), draw_material(rng, "wood")))
    elif rng.uniform() < 0.35:  # stretchers low between the legs
        z = top * rng.uniform(0.15, 0.3)
        f = 1.0 - z / top
        ring = corners + (feet - corners) * f
        ring = np.vstack([ring, ring[:1]])
        for p, q in zip(ring[:-1], ring[1:], strict=True):
            pieces.append(P.rod((*p, z), (*q, z), r * 0.45, 8))
    return [Part("legs", P.merge(pieces), frame), *out]


def _pedestal(rng, top: float, span: float):
    column_r = span * rng.uniform(0.04, 0.08)
    profile = [
        (0.0, 0.0),
        (column_r, 0.0),
        (column_r * rng.uniform(0.6, 1.0), top * 0.5),
        (column_r, top),
        (0.0, top),
    ]
    pieces = [P.lathe(profile, _SEGMENTS, crease=np.pi)]
    pieces.append(
        P.translate(P.cylinder(span * rng.uniform(0.15, 0.25), 0.03, _SEGMENTS), (0, 0, top - 0.015))
    )
    if rng.uniform() < 0.5:  # a disc or a low cone
        reach = span * rng.uniform(0.25, 0.38)
        pieces.append(
            P.lathe(
                [(0, 0), (reach, 0), (reach, 0.02), (column_r * 1.5, rng.uniform(0.04, 0.1)), (0, 0.1)],
                _SEGMENTS,
            )
        )
    else:  # four (or three) splayed feet
        feet = int(rng.choice([3, 4], p=[0.3, 0.7]))
        reach = span * rng.uniform(0.3, 0.42)
        for k in range(feet):
            a = 2.0 * np.pi * k / feet
            tip = reach * np.array([np.cos(a), np.sin(a)])
            foot = P.box((reach, 0.05, 0.05))
            pieces.append(P.translate(P.rotate(foot, a, "z"), (*(tip / 2.0), 0.025)))
    return P.merge(pieces)


def _trestles(rng, top: float, length: float, width: float):
    x = length / 2.0 - rng.uniform(0.12, 0.25) * length / 2.0
    post_w = rng.uniform(0.05, 0.12)
    foot_len = width * rng.uniform(0.7, 0.9)
    pieces = []
    for sx in (1, -1):
        pieces.append(P.translate(P.box((post_w, post_w * 1.2, top)), (sx * x, 0, top / 2.0)))
        pieces.append(P.translate(P.rounded_box((post_w * 1.4, foot_len, 0.05), 0.01, 2), (sx * x, 0, 0.025)))
        pieces.append(P.translate(P.box((post_w * 1.2, foot_len * 0.9, 0.04)), (sx * x, 0, top - 0.02)))
    beam_z = top * rng.uniform(0.25, 0.6)
    pieces.append(P.translate(P.box((2 * x, 0.05, 0.08)), (0, 0, beam_z)))
    return P.merge(pieces)
