"""Birdhouse: a small box or cylinder (entrance facing +x) under a roof, a hole, maybe a perch.

Variation: body (upright box, wide box, cylinder), gable roof with overhangs and pitch, single
slope roof, flat roof, conical roof on a round body; one or two entrance holes, a perch rod or
none, a mounting post stub, a hanging ring or a base plate, a chimney sometimes; painted, natural
wood or two-tone finishes.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.2, 0.45)  # largest extent in metres
SIZE_AXIS = "max"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    body = str(rng.choice(["box", "wide", "round"], p=[0.5, 0.25, 0.25]))
    w = rng.uniform(0.14, 0.2)  # y width
    d = w * rng.uniform(0.85, 1.15)  # x depth
    h = w * (rng.uniform(1.1, 1.6) if body != "wide" else rng.uniform(0.7, 0.95))
    if body == "wide":
        w *= rng.uniform(1.4, 1.8)
    t = 0.015
    parts = []
    wood = draw_material(rng, "wood")
    paint = draw_material(rng, str(rng.choice(["wood", "plastic", "ceramic"], p=[0.4, 0.35, 0.25])))
    if body == "round":
        radius = d / 2
        shell = P.translate(P.cylinder(radius, h, 24), (0, 0, h / 2))
        front_x = radius
        roof_kind = str(rng.choice(["cone", "flat"], p=[0.8, 0.2]))
    else:
        shell = P.translate(P.box((d, w, h)), (0, 0, h / 2))
        front_x = d / 2
        roof_kind = str(rng.choice(["gable", "slope", "flat"], p=[0.65, 0.2, 0.15]))
    parts.append(Part("body", shell, paint))

    over = rng.uniform(0.02, 0.06)
    if roof_kind == "gable":  # two boards meeting at a ridge along x
        pitch = np.radians(rng.uniform(30, 50))
        half = (w / 2 + over) / np.cos(pitch)
        boards = []
        for s in (1, -1):
            b = P.box((d + 2 * over, half, t))
            b = P.rotate(b, s * -pitch, "x")
            boards.append(P.translate(b, (0, s * (w / 2 + over) / 2, h + (w / 2 + over) / 2 * np.tan(pitch))))
        roof = P.merge(boards)
        gable = np.array([(-w / 2, 0.0), (w / 2, 0.0), (0.0, w / 2 * np.tan(pitch))])
        ends = [
            P.translate(
                P.rotate(P.rotate(P.extrude(gable, t), np.pi / 2, "x"), np.pi / 2, "z"),
                (s * (d / 2 - t / 2), 0, h),
            )
            for s in (1, -1)
        ]
        parts[0] = Part("body", P.merge([shell, *ends]), paint)
        ridge = h + (w / 2 + over) * np.tan(pitch)
    elif roof_kind == "slope":
        tilt = np.radians(rng.uniform(10, 25))
        roof = P.translate(P.rotate(P.box((d + 2 * over, w + 2 * over, t)), tilt, "y"), (0, 0, h + 0.01))
        ridge = h + (d / 2 + over) * np.sin(tilt)
    elif roof_kind == "cone":
        rise = d * rng.uniform(0.4, 0.9)
        roof = P.translate(P.frustum(d / 2 + over, 0.005, rise, 24), (0, 0, h + rise / 2))
        ridge = h + rise
    else:
        radius = d / 2 + over
        roof = (
            P.translate(P.cylinder(radius, t * 1.5, 24), (0, 0, h + t))
            if body == "round"
            else P.translate(P.box((d + 2 * over, w + 2 * over, t * 1.5)), (0, 0, h + t))
        )
        ridge = h + t * 2
    roof_mat = draw_material(rng, str(rng.choice(["wood", "plastic", "metal"], p=[0.5, 0.3, 0.2])))
    parts.append(Part("roof", roof, roof_mat))

    # Entrance hole(s) and perch on the front face.
    holes = 2 if body == "wide" and rng.uniform() < 0.6 else 1
    hole_r = rng.uniform(0.016, 0.024)
    zh = h * rng.uniform(0.55, 0.72)
    ys = [0.0] if holes == 1 else [-w / 4, w / 4]
    discs = [
        P.translate(P.rotate(P.cylinder(hole_r, 0.006, 16), np.pi / 2, "y"), (front_x + 0.001, y, zh))
        for y in ys
    ]
    parts.append(Part("hole", P.merge(discs), Material((0.04, 0.03, 0.02), roughness=1.0)))
    if rng.uniform() < 0.65:
        perch = [
            P.rod(
                (front_x - 0.005, y, zh - hole_r * 2.2),
                (front_x + rng.uniform(0.03, 0.06), y, zh - hole_r * 2.2),
                0.004,
                8,
            )
            for y in ys
        ]
        parts.append(Part("perch", P.merge(perch), wood))

    mount = str(rng.choice(["post", "ring", "plate", "none"], p=[0.35, 0.25, 0.25, 0.15]))
    if mount == "post":
        post_h = rng.uniform(0.06, 0.2)
        parts.append(Part("post", P.translate(P.box((0.04, 0.04, post_h)), (0, 0, -post_h / 2)), wood))
    elif mount == "ring":
        ring = P.rotate(P.torus(0.02, 0.004, major_segments=16, minor_segments=6), np.pi / 2, "x")
        parts.append(Part("hanger", P.translate(ring, (0, 0, ridge + 0.02)), draw_material(rng, "metal")))
    elif mount == "plate":
        plate = P.translate(P.box((d + rng.uniform(0.04, 0.1), w + 0.03, 0.015)), (0.02, 0, -0.0075))
        parts.append(Part("base", plate, wood))
    if roof_kind == "gable" and rng.uniform() < 0.2:
        parts.append(
            Part("chimney", P.translate(P.box((0.03, 0.03, 0.05)), (-d / 4, w / 5, ridge - 0.005)), paint)
        )
    return parts
