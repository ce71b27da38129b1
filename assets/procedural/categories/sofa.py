"""Sofa: an upholstered base with 2-4 seat cushions, back cushions or a solid back, arms, feet
or a plinth; the sitter faces +x.

Variation: length (2- to 4-seater), seat depth and height, back height and recline, cushion
count and thickness, back style (loose cushions or one tight back), arm style (none, square
track, rolled, low slope) and width, legs (short feet, tall tapered legs, or a plinth to the
floor), an optional chaise on one end (an L shape), optional throw pillows.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (1.5, 2.7)  # length (y) in metres
SIZE_AXIS = "y"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    seats = int(rng.choice([2, 3, 4], p=[0.4, 0.45, 0.15]))
    seat_w = rng.uniform(0.5, 0.7)
    arm_style = str(rng.choice(["none", "track", "rolled", "slope"], p=[0.12, 0.4, 0.3, 0.18]))
    arm_w = 0.0 if arm_style == "none" else rng.uniform(0.12, 0.28)
    inner = seats * seat_w
    length = inner + 2 * arm_w
    depth = rng.uniform(0.8, 1.0)
    legs = str(rng.choice(["feet", "tall", "plinth"], p=[0.45, 0.3, 0.25]))
    leg_h = {"feet": rng.uniform(0.04, 0.1), "tall": rng.uniform(0.14, 0.22), "plinth": 0.0}[legs]
    base_top = leg_h + rng.uniform(0.18, 0.3)
    cushion_t = rng.uniform(0.1, 0.18)
    back_t = rng.uniform(0.15, 0.25)
    back_h = rng.uniform(0.75, 0.95)
    arm_h = min(base_top + cushion_t + rng.uniform(0.05, 0.25), back_h - 0.05)

    cover = draw_material(rng, "fabric")
    accent = cover if rng.uniform() < 0.6 else draw_material(rng, "fabric")
    soft = rng.uniform(0.02, 0.06)

    base = [
        P.translate(
            P.rounded_box((depth, inner + 0.02, base_top - leg_h), 0.02, 2), (0, 0, (base_top + leg_h) / 2.0)
        )
    ]
    chaise = rng.uniform() < 0.25
    chaise_side = float(rng.choice([1.0, -1.0]))
    chaise_len = rng.uniform(0.55, 0.8) if chaise else 0.0
    if chaise:  # the end seat runs forward
        y = chaise_side * (inner / 2.0 - seat_w / 2.0)
        base.append(
            P.translate(
                P.rounded_box((chaise_len, seat_w, base_top - leg_h), 0.02, 2),
                (depth / 2.0 + chaise_len / 2.0 - 0.01, y, (base_top + leg_h) / 2.0),
            )
        )
    # Back: a frame behind the cushions.
    back_frame = P.translate(
        P.rounded_box((back_t, length, back_h - leg_h), soft, 2),
        (-depth / 2.0 + back_t / 2.0, 0, (back_h + leg_h) / 2.0),
    )
    parts = [Part("base", P.merge(base + [back_frame]), cover)]

    seat_depth = depth - back_t * (0.5 if rng.uniform() < 0.5 else 1.0)
    cushions, backs = [], []
    ys = -inner / 2.0 + seat_w * (np.arange(seats) + 0.5)
    for i, y in enumerate(ys):
        d = seat_depth
        x = depth / 2.0 - seat_depth / 2.0
        if chaise and ((chaise_side > 0 and i == seats - 1) or (chaise_side < 0 and i == 0)):
            d, x = seat_depth + chaise_len, depth / 2.0 + chaise_len / 2.0 - seat_depth / 2.0
        cushions.append(
            P.translate(
                P.rounded_box((d - 0.01, seat_w - 0.01, cushion_t), soft, 3),
                (x - 0.005, y, base_top + cushion_t / 2.0),
            )
        )
    parts.append(Part("seat_cushions", P.merge(cushions), accent))
    if rng.uniform() < 0.7:  # loose back cushions, leaning back
        recline = np.radians(rng.uniform(5.0, 18.0))
        bc_h = (back_h - base_top - cushion_t) * rng.uniform(0.85, 1.1)
        bc_t = rng.uniform(0.12, 0.2)
        n_back = seats if rng.uniform() < 0.8 else max(seats - 1, 1)
        bw = inner / n_back
        for y in -inner / 2.0 + bw * (np.arange(n_back) + 0.5):
            c = P.rounded_box((bc_t, bw - 0.01, bc_h), soft * 1.5, 3)
            c = P.rotate(c, -recline, "y")
            backs.append(
                P.translate(
                    c, (-depth / 2.0 + back_t * 0.75 + bc_t / 2.0, y, base_top + cushion_t + bc_h / 2.0)
                )
            )
        parts.append(Part("back_cushions", P.merge(backs), accent))

    if arm_style != "none":
        arms = []
        for s in (1.0, -1.0):
            y = s * (inner / 2.0 + arm_w / 2.0)
            if arm_style == "track":
                arms.append(
                    P.translate(
                        P.rounded_box((depth, arm_w, arm_h - leg_h), soft, 2), (0, y, (arm_h + leg_h) / 2.0)
                    )
                )
            elif arm_style == "rolled":
                body_h = arm_h - leg_h - arm_w * 0.4
                arms.append(
                    P.translate(
                        P.rounded_box((depth, arm_w * 0.85, body_h), soft, 2), (0, y, leg_h + body_h / 2.0)
                    )
                )
                roll = P.rotate(P.cylinder(arm_w * 0.6, depth + 0.04, 16), np.pi / 2.0, "y")
                arms.append(P.translate(roll, (0.02, y + s * arm_w * 0.05, arm_h - arm_w * 0.5)))
            else:  # slope: a wedge falling to the front
                prof = np.array(
                    [
                        (-depth / 2, leg_h),
                        (depth / 2, leg_h),
                        (depth / 2, arm_h - 0.15),
                        (0.0, arm_h),
                        (-depth / 2, arm_h),
                    ]
                )
                wedge = P.rotate(P.extrude(prof, arm_w), np.pi / 2.0, "x")
                arms.append(P.translate(wedge, (0, y, 0)))
        parts.append(Part("arms", P.merge(arms), cover))

    if legs != "plinth":
        wood = draw_material(rng, str(rng.choice(["wood", "metal"], p=[0.7, 0.3])))
        count_y = 2 if length < 2.0 else 3
        feet = []
        r = rng.uniform(0.02, 0.035)
        for x in (depth / 2.0 - 0.06, -depth / 2.0 + 0.06):
            for y in np.linspace(-length / 2.0 + 0.06, length / 2.0 - 0.06, count_y):
                leg = P.frustum(r * (0.6 if legs == "tall" else 1.0), r, leg_h, 12)
                feet.append(P.translate(leg, (x, y, leg_h / 2.0)))
        if chaise:
            yc = chaise_side * (inner / 2.0 - seat_w / 2.0)
            feet.append(
                P.translate(
                    P.frustum(r * 0.8, r, leg_h, 12), (depth / 2.0 + chaise_len - 0.06, yc, leg_h / 2)
                )
            )
        parts.append(Part("legs", P.merge(feet), wood))

    if rng.uniform() < 0.4:  # throw pillows in the corners
        size = rng.uniform(0.35, 0.5)
        pillows = []
        for s in (1.0, -1.0):
            p = P.rotate(P.rounded_box((0.1, size, size), 0.04, 3), -0.3, "y")
            p = P.rotate(p, s * 0.15, "z")
            pillows.append(
                P.translate(
                    p,
                    (
                        -depth / 2.0 + back_t + 0.12,
                        s * (inner / 2.0 - size / 2.0 - 0.05),
                        base_top + cushion_t + size / 2.0 - 0.03,
                    ),
                )
            )
        parts.append(Part("pillows", P.merge(pillows), draw_material(rng, "fabric")))
    return parts
