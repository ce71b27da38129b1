"""Chair: a seat, a back on the -x side (a sitter faces +x), legs or a pedestal, maybe armrests.

Variation: seat size, shape (square, rounded, round) and thickness; back style (solid panel,
vertical or horizontal slats between two posts, open frame with rails), height and recline;
support (3, 4 or 5 legs, round or square or tapered, straight or splayed, with or without
stretchers; or a pedestal column on a 4- or 5-arm star base with casters); armrests or none;
wood, metal or plastic frame with fabric, plastic or matching seat.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (0.75, 1.1)  # total height in metres
SIZE_AXIS = "z"
SYMMETRY = Symmetry.none()  # the back breaks every rotation


def build(rng: np.random.Generator) -> list[Part]:
    seat_h = rng.uniform(0.42, 0.5)
    width, depth = rng.uniform(0.4, 0.55), rng.uniform(0.38, 0.52)
    support = rng.choice(["legs", "pedestal"], p=[0.72, 0.28])
    round_seat = rng.uniform() < (0.35 if support == "pedestal" else 0.12)
    thick = rng.uniform(0.025, 0.08)

    frame = draw_material(rng, str(rng.choice(["wood", "metal", "plastic"], p=[0.5, 0.3, 0.2])))
    cover = frame if rng.uniform() < 0.4 else draw_material(rng, str(rng.choice(["fabric", "plastic"])))

    if round_seat:
        seat = P.translate(P.cylinder(width / 2.0, thick, 32), (0, 0, seat_h - thick / 2.0))
    else:
        corner = rng.uniform(0.005, 0.06)
        seat = P.translate(P.rounded_box((depth, width, thick), corner, 3), (0, 0, seat_h - thick / 2.0))
    seat_depth = width if round_seat else depth
    parts = [Part("seat", seat, cover)]

    back = _back(rng, seat_h, width, seat_depth, round_seat)
    parts.append(Part("back", back, cover if rng.uniform() < 0.7 else frame))

    if support == "legs":
        parts.append(Part("legs", _legs(rng, seat_h - thick, width, seat_depth, round_seat), frame))
    else:
        base, casters = _pedestal(rng, seat_h - thick)
        parts.append(Part("base", base, frame))
        if casters is not None:
            parts.append(Part("casters", casters, draw_material(rng, "rubber")))

    if rng.uniform() < 0.4:
        parts.append(Part("armrests", _armrests(rng, seat_h, width, seat_depth, round_seat), frame))
    return parts


def _back(rng, seat_h: float, width: float, depth: float, round_seat: bool):
    """The backrest, standing on the rear edge of the seat and leaning back a little."""
    height = rng.uniform(0.3, 0.5)
    recline = rng.uniform(0.0, 0.25)  # radians
    x_rear = -depth / 2.0 + (0.06 * depth if round_seat else 0.0)
    w = width * (rng.uniform(0.6, 0.85) if round_seat else rng.uniform(0.85, 1.0))
    t = rng.uniform(0.02, 0.05)
    style = rng.choice(["solid", "slats", "frame"], p=[0.45, 0.3, 0.25])
    pieces = []
    if style == "solid":
        panel_h = height * rng.uniform(0.55, 1.0)
        pieces.append(
            P.translate(
                P.rounded_box((t, w, panel_h), rng.uniform(0.005, 0.05), 3), (0, 0, height - panel_h / 2.0)
            )
        )
        if panel_h < height * 0.95:  # panel on two posts
            post = rng.uniform(0.012, 0.025)
            for y in (-w / 2.5, w / 2.5):
                pieces.append(
                    P.translate(
                        P.box((t * 0.8, 2 * post, height - panel_h + 0.02)), (0, y, (height - panel_h) / 2.0)
                    )
                )
    else:
        post = rng.uniform(0.012, 0.025)
        for y in (-(w / 2.0 - post), w / 2.0 - post):
            pieces.append(P.translate(P.box((t, 2 * post, height)), (0, y, height / 2.0)))
        top = rng.uniform(0.04, 0.1)
        pieces.append(P.translate(P.rounded_box((t, w, top), 0.008, 2), (0, 0, height - top / 2.0)))
        inner = w - 4 * post
        if style == "slats":
            count = int(rng.integers(2, 6))
            if rng.uniform() < 0.5:  # vertical slats
                for y in np.linspace(-inner / 2.0, inner / 2.0, count + 2)[1:-1]:
                    pieces.append(
                        P.translate(
                            P.box((t * 0.6, inner / (2.5 * count), height - top)),
                            (0, y, (height - top) / 2.0),
                        )
                    )
            else:  # horizontal slats
                for z in np.linspace(0.05, height - top, count + 1)[:-1]:
                    pieces.append(P.translate(P.box((t * 0.6, inner + 0.01, 0.025)), (0, 0, z + 0.02)))
        else:  # open frame: one or two rails
            for z in np.linspace(0.06, height - top, int(rng.integers(1, 3)) + 1)[:-1]:
                pieces.append(P.translate(P.box((t * 0.8, inner + 0.01, 0.02)), (0, 0, z)))
    back = P.merge(pieces)
    back = P.rotate(back, -recline, "y")  # lean the top towards -x
    return P.translate(back, (x_rear + t / 2.0, 0, seat_h - 0.005))


def _legs(rng, top: float, width: float, depth: float, round_seat: bool):
    count = (
        int(rng.choice([3, 4, 5], p=[0.15, 0.7, 0.15]))
        if round_seat
        else int(rng.choice([3, 4], p=[0.1, 0.9]))
    )
    shape = rng.choice(["round", "square", "tapered"])
    r = rng.uniform(0.012, 0.028)
    splay = rng.uniform(0.0, 0.08) if rng.uniform() < 0.5 else 0.0
    inset = rng.uniform(0.03, 0.08)
    if count == 4 and not round_seat:
        feet_top = [
            (sx * (depth / 2.0 - inset), sy * (width / 2.0 - inset)) for sx in (1, -1) for sy in (1, -1)
        ]
    else:
        radius = min(width, depth) / 2.0 - inset
        start = np.pi if count % 2 else np.pi / count  # odd counts: one leg at the back
        angles = start + 2.0 * np.pi * np.arange(count) / count
        feet_top = [(radius * np.cos(a), radius * np.sin(a)) for a in angles]
    pieces = []
    feet = []
    for x, y in feet_top:
        out = np.array([x, y]) / max(np.hypot(x, y), 1e-9)
        fx, fy = np.array([x, y]) + out * splay * top
        feet.append((fx, fy))
        a, b = (x, y, top), (fx, fy, 0.0)
        if shape == "round":
            pieces.append(P.rod(b, a, r, 12))
        elif shape == "square":
            length = float(np.linalg.norm(np.subtract(a, b)))
            leg = P.align(P.box((2 * r, 2 * r, length)), np.subtract(a, b))
            pieces.append(P.translate(leg, np.add(a, b) / 2.0))
        else:
            length = float(np.linalg.norm(np.subtract(a, b)))
            leg = P.align(P.frustum(r * 0.55, r * 1.2, length, 12), np.subtract(a, b))
            pieces.append(P.translate(leg, np.add(a, b) / 2.0))
    if rng.uniform() < 0.45:  # stretchers between neighbouring legs
        z = top * rng.uniform(0.2, 0.4)
        f = z / top
        ring = [
            np.array([x, y]) * (1 - f) + np.array(ft) * f for (x, y), ft in zip(feet_top, feet, strict=True)
        ]
        order = np.argsort([np.arctan2(p[1], p[0]) for p in ring])
        for i, j in zip(order, np.roll(order, -1), strict=True):
            pieces.append(P.rod((*ring[i], z), (*ring[j], z), r * 0.5, 8))
    return P.merge(pieces)


def _pedestal(rng, top: float):
    """A column on a star base; office-style bases get casters."""
    arms = int(rng.choice([4, 5], p=[0.3, 0.7]))
    reach = rng.uniform(0.25, 0.33)
    column_r = rng.uniform(0.02, 0.04)
    casters = rng.uniform() < 0.6
    lift = 0.05 if casters else 0.0
    arm_z = lift + 0.02
    pieces = [
        P.translate(P.cylinder(column_r, top - arm_z, 20), (0, 0, (top + arm_z) / 2.0)),
        P.translate(P.cylinder(column_r * 1.8, 0.04, 20), (0, 0, arm_z + 0.02)),
    ]
    wheels = []
    for k in range(arms):
        a = 2.0 * np.pi * k / arms + np.pi / arms
        tip = np.array([reach * np.cos(a), reach * np.sin(a)])
        pieces.append(P.rod((0, 0, arm_z + 0.01), (*tip, arm_z), 0.018, 10))
        if casters:
            wheels.append(P.translate(P.sphere(0.025, 12), (*tip, 0.025)))
    if not casters:  # a flat disc instead of a star, sometimes
        if rng.uniform() < 0.5:
            pieces = pieces[:2] + [P.translate(P.cylinder(reach * 0.8, 0.02, 32), (0, 0, 0.01))]
    return P.merge(pieces), (P.merge(wheels) if wheels else None)


def _armrests(rng, seat_h: float, width: float, depth: float, round_seat: bool):
    height = rng.uniform(0.18, 0.26)
    length = depth * rng.uniform(0.65, 0.95)
    t = rng.uniform(0.025, 0.05)
    x_front = -depth / 2.0 + length
    if round_seat:  # posts stand on the rim of the round seat
        length = min(length, 0.5 * depth + 0.04)
        x_front = -depth / 2.0 + length
        y = float(np.sqrt(max((depth / 2.0) ** 2 - (x_front - 0.04) ** 2, 0.0))) - t
    else:
        y = width / 2.0 + rng.uniform(-0.02, 0.03)
    rest = P.translate(
        P.rounded_box((length, 2 * t, 0.03), 0.01, 2), (-depth / 2.0 + length / 2.0, y, seat_h + height)
    )
    post = P.rod((x_front - 0.04, y, seat_h - 0.02), (x_front - 0.04, y, seat_h + height), t * 0.6, 10)
    side = P.merge([rest, post])
    return P.merge([side, P.mirror(side, "y")])
