"""Display: a screen facing +x in a bezel, on a stand, a wall bracket or (CRT) a deep housing.

Variation: style (flat monitor, wide TV, curved-back monitor, CRT monitor with a tapered back);
aspect ratio (4:3, 16:10, 16:9, 21:9), panel thickness, thin or thick bezel, a chin, stand
(pedestal neck on a rectangular or round base, two splayed feet at the ends, a V foot, a wall
bracket with no stand), neck height, back bulge, finishes.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.35, 1.2)  # largest extent in metres
SIZE_AXIS = "max"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["monitor", "tv", "crt"], p=[0.5, 0.3, 0.2]))
    aspect = float(rng.choice([4 / 3, 16 / 10, 16 / 9, 21 / 9], p=[0.1, 0.25, 0.5, 0.15]))
    if style == "crt":
        aspect = 4 / 3
    W = rng.uniform(0.45, 0.8) if style != "tv" else rng.uniform(0.9, 1.4)
    if style == "crt":
        W = rng.uniform(0.35, 0.45)
    H = W / aspect
    bezel = W * (rng.uniform(0.005, 0.02) if rng.uniform() < 0.6 else rng.uniform(0.03, 0.07))
    if style == "crt":
        bezel = W * rng.uniform(0.06, 0.1)
    chin = H * rng.uniform(0.0, 0.12) if style != "crt" else H * rng.uniform(0.08, 0.18)
    T = rng.uniform(0.012, 0.04) if style != "crt" else W * rng.uniform(0.12, 0.2)
    frame_mat = (
        draw_material(rng, "plastic") if rng.uniform() < 0.4 else Material((0.08, 0.08, 0.09), roughness=0.5)
    )
    if style == "crt":
        beige = float(rng.uniform(0.75, 0.9))
        frame_mat = (
            Material((beige, beige * 0.97, beige * 0.9), roughness=0.6) if rng.uniform() < 0.7 else frame_mat
        )
    PW, PH = W + 2 * bezel, H + 2 * bezel + chin

    # Stand first: it sets the height of the panel's bottom edge.
    stand = str(rng.choice(["pedestal", "round", "feet", "vfoot", "wall"], p=[0.35, 0.2, 0.2, 0.1, 0.15]))
    if style == "crt":
        stand = str(rng.choice(["none", "round"]))
    if style == "tv" and stand in ("pedestal", "round"):
        stand = str(rng.choice(["feet", "pedestal"]))
    lift = {
        "pedestal": (0.08, 0.2),
        "round": (0.06, 0.16),
        "feet": (0.03, 0.1),
        "vfoot": (0.05, 0.15),
        "wall": (0.0, 0.0),
        "none": (0.0, 0.0),
    }[stand]
    lift = rng.uniform(*lift)
    z0 = lift + 0.015
    zc = z0 + PH / 2
    frame = [P.translate(P.rounded_box((T, PW, PH), min(T * 0.4, 0.01), 2), (0, 0, zc))]
    back_depth = 0.0
    if style == "crt":  # a tapered tube housing behind the frame
        back_depth = W * rng.uniform(0.6, 0.9)
        f = rng.uniform(0.45, 0.65)
        pts = [(-T / 2, sy * PW / 2 * 0.98, zc + sz * PH / 2 * 0.98) for sy in (1, -1) for sz in (1, -1)]
        pts += [
            (-T / 2 - back_depth, sy * PW / 2 * f, zc - PH * 0.08 + sz * PH / 2 * f)
            for sy in (1, -1)
            for sz in (1, -1)
        ]
        frame.append(P.convex_hull(np.asarray(pts)))
    elif rng.uniform() < 0.6:  # a bulge on the back for the electronics
        back_depth = T * rng.uniform(0.8, 2.0)
        bulge = P.rounded_box(
            (back_depth, PW * rng.uniform(0.4, 0.8), PH * rng.uniform(0.4, 0.7)), back_depth * 0.4, 2
        )
        frame.append(P.translate(bulge, (-T / 2 - back_depth / 2 + 0.005, 0, zc - PH * 0.05)))
    parts = [Part("frame", P.merge(frame), frame_mat)]
    screen = P.translate(P.box((0.004, W, H)), (T / 2 + 0.001, 0, z0 + bezel + chin + H / 2))
    glow = float(rng.uniform(0.02, 0.12))
    parts.append(
        Part("screen", screen, Material((glow, glow * 1.1, glow * 1.3), roughness=0.05, metallic=0.2))
    )

    stand_mat = frame_mat if rng.uniform() < 0.6 else draw_material(rng, "metal")
    pieces = []
    x_back = -T / 2 - (back_depth * 0.5 if style != "crt" else back_depth * 0.4)
    if stand in ("pedestal", "round"):
        neck_w = PW * rng.uniform(0.06, 0.15)
        neck_top = zc + PH * rng.uniform(0.0, 0.2)
        nx = -T / 2 - (back_depth * 0.6 if style != "crt" else 0.0) - 0.02
        if style != "crt":
            pieces.append(P.translate(P.box((0.025, neck_w, neck_top)), (nx, 0, neck_top / 2)))
        if stand == "pedestal":
            bd, bw = rng.uniform(0.15, 0.25), PW * rng.uniform(0.3, 0.5)
            pieces.append(P.translate(P.rounded_box((bd, bw, 0.015), 0.02, 2), (nx + bd * 0.25, 0, 0.0075)))
        else:
            br = rng.uniform(0.1, 0.15) if style != "crt" else W * 0.3
            pieces.append(
                P.translate(
                    P.cylinder(br, 0.015, 32),
                    (nx + (0.05 if style != "crt" else -back_depth * 0.3), 0, 0.0075),
                )
            )
            if style == "crt":
                pieces.append(P.translate(P.cylinder(br * 0.6, z0, 24), (nx - back_depth * 0.3, 0, z0 / 2)))
    elif stand == "feet":
        spread = PW * rng.uniform(0.3, 0.42)
        for s in (1, -1):
            y = s * spread
            pieces.append(P.rod((0.0, y, z0 + 0.03), (0.12, y * 1.05, 0.0), 0.01 * PW, 8))
            pieces.append(P.rod((0.0, y, z0 + 0.03), (-0.1, y * 1.05, 0.0), 0.01 * PW, 8))
    elif stand == "vfoot":
        ny = 0.0
        pieces.append(P.translate(P.box((0.025, PW * 0.05, zc)), (x_back, ny, zc / 2)))
        for s in (1, -1):
            pieces.append(P.rod((x_back, 0, 0.01), (x_back + 0.18, s * PW * 0.18, 0.01), 0.012, 8))
    elif stand == "wall":
        plate = P.box((0.01, PW * 0.35, PH * 0.4))
        pieces.append(P.translate(plate, (-T / 2 - back_depth - 0.03, 0, zc)))
        pieces.append(P.translate(P.box((0.03, 0.04, 0.04)), (-T / 2 - back_depth - 0.015, 0, zc)))
    if pieces:
        parts.append(Part("stand", P.merge(pieces), stand_mat))
    if rng.uniform() < 0.4 and style != "tv":
        led = P.translate(
            P.box((0.003, 0.008, 0.004)), (T / 2 + 0.001, PW / 2 - bezel - 0.02, z0 + max(chin, bezel) / 2)
        )
        parts.append(Part("led", led, Material((0.2, 0.9, 0.3), roughness=0.2)))
    return parts
