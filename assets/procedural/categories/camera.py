"""Camera: a body with a lens along +x (the subject side), buttons and dials on top.

Variation: style (DSLR with a grip, a pentaprism hump and a long zoom lens; mirrorless with a
small viewfinder hump and a short lens; flat-topped compact with a small barrel; retro
rangefinder with a viewfinder window; chunky instant camera with a big lens and flash);
proportions, lens length, radius and number of rings, lens hood, flash, strap lugs, dial count,
black / silver / two-tone finishes.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.09, 0.25)  # largest extent in metres (a compact's width to a DSLR with a zoom)
SIZE_AXIS = "max"
SYMMETRY = Symmetry.none()


def _along_x(mesh):
    return P.rotate(mesh, np.pi / 2, "y")


def build(rng: np.random.Generator) -> list[Part]:
    style = str(
        rng.choice(["dslr", "mirrorless", "compact", "rangefinder", "instant"], p=[0.3, 0.2, 0.2, 0.15, 0.15])
    )
    W, H, D = {
        "dslr": ((0.13, 0.15), (0.085, 0.1), (0.065, 0.08)),
        "mirrorless": ((0.115, 0.13), (0.065, 0.08), (0.04, 0.055)),
        "compact": ((0.09, 0.11), (0.05, 0.065), (0.02, 0.03)),
        "rangefinder": ((0.12, 0.14), (0.065, 0.08), (0.03, 0.04)),
        "instant": ((0.1, 0.15), (0.09, 0.12), (0.08, 0.11)),
    }[style]
    W, H, D = rng.uniform(*W), rng.uniform(*H), rng.uniform(*D)
    finish = str(rng.choice(["black", "silver", "colour"], p=[0.55, 0.25, 0.2]))
    if style == "instant":
        finish = str(rng.choice(["colour", "black"], p=[0.8, 0.2]))
    dark = Material((0.05, 0.05, 0.05), roughness=0.6)
    if finish == "black":
        body_mat = Material((0.07, 0.07, 0.07), roughness=float(rng.uniform(0.4, 0.7)))
    elif finish == "silver":
        body_mat = draw_material(rng, "metal")
    else:
        body_mat = draw_material(rng, "plastic")
    parts = []
    radius = min(D, H) * (0.15 if style in ("compact", "instant") else rng.uniform(0.1, 0.3))
    body = [P.rounded_box((D, W, H), radius, 3)]
    top = H / 2
    trim = []
    if style in ("dslr", "mirrorless"):
        hump_h = H * (rng.uniform(0.22, 0.32) if style == "dslr" else rng.uniform(0.12, 0.2))
        hw, hd = W * (0.35 if style == "dslr" else 0.25), D * 0.8
        pts = [(x, y, 0.0) for x in (-hd / 2, hd / 2) for y in (-hw / 2, hw / 2)]
        pts += [(x, y, hump_h) for x in (-hd / 2, hd * 0.1) for y in (-hw / 3, hw / 3)]
        hump_y = 0.0 if style == "dslr" else rng.uniform(-0.2, 0.3) * W
        body.append(P.translate(P.convex_hull(np.asarray(pts)), (0, hump_y, top - 0.002)))
        grip = P.rounded_box((D * 0.5, W * 0.22, H * 0.95), W * 0.06, 3)
        body.append(P.translate(grip, (D / 2, -W / 2 + W * 0.11, -H * 0.02)))
    if style == "rangefinder":  # viewfinder and rangefinder windows on the front top corners
        for y, s in ((W * 0.32, 0.018), (-W * 0.35, 0.012)):
            trim.append(P.translate(P.box((0.003, s * 1.4, s)), (D / 2 + 0.001, y, top - H * 0.2)))
    if style == "instant":  # a flash bar across the top front and a slot
        trim.append(P.translate(P.box((0.004, W * 0.35, H * 0.15)), (D / 2 + 0.001, W * 0.2, top - H * 0.15)))
        trim.append(
            P.translate(P.box((0.003, W * 0.12, H * 0.12)), (D / 2 + 0.001, -W * 0.3, top - H * 0.15))
        )
    if style == "compact" and rng.uniform() < 0.7:
        trim.append(P.translate(P.box((0.003, W * 0.15, H * 0.14)), (D / 2 + 0.001, W * 0.3, top - H * 0.18)))
    parts.append(Part("body", P.merge(body), body_mat))

    # Lens: a stack of cylinders along +x with a dark front element.
    lens_r = {
        "dslr": (0.032, 0.042),
        "mirrorless": (0.026, 0.034),
        "compact": (0.012, 0.018),
        "rangefinder": (0.02, 0.026),
        "instant": (0.022, 0.032),
    }[style]
    lens_r = rng.uniform(*lens_r)
    lens_l = {
        "dslr": (0.05, 0.14),
        "mirrorless": (0.025, 0.08),
        "compact": (0.004, 0.03),
        "rangefinder": (0.02, 0.04),
        "instant": (0.01, 0.025),
    }[style]
    lens_l = rng.uniform(*lens_l)
    lens_y = 0.0 if style in ("dslr", "instant") else rng.uniform(0.0, 0.12) * W
    if style == "mirrorless":
        lens_y = W * rng.uniform(0.0, 0.1)
    lens_z = -H * 0.05 if style != "instant" else -H * 0.08
    rings = int(rng.integers(1, 4)) if style in ("dslr", "mirrorless") else 1
    lens = []
    x = D / 2
    for k in range(rings):
        seg = lens_l / rings
        r = lens_r * (1.0 + 0.08 * (k % 2)) * (1.0 + 0.05 * k)
        lens.append(P.translate(_along_x(P.cylinder(r, seg, 24)), (x + seg / 2, lens_y, lens_z)))
        x += seg
    hood = style in ("dslr", "mirrorless") and rng.uniform() < 0.3
    if hood:
        hl = lens_r * rng.uniform(0.5, 1.0)
        lens.append(
            P.translate(
                _along_x(P.cylinder(lens_r * 1.35, hl, 24, inner_radius=lens_r * 1.25)),
                (x + hl / 2, lens_y, lens_z),
            )
        )
    lens_mat = dark if rng.uniform() < 0.75 or finish == "colour" else body_mat
    parts.append(Part("lens", P.merge(lens), lens_mat))
    glass = P.translate(_along_x(P.cylinder(lens_r * 0.8, 0.003, 24)), (x + 0.0015, lens_y, lens_z))
    parts.append(Part("glass", glass, Material((0.1, 0.15, 0.25), roughness=0.05, metallic=0.3)))

    # Controls on top: a shutter button, one or two dials, maybe a hot shoe and strap lugs.
    controls = [P.translate(P.cylinder(0.006, 0.006, 12), (D * 0.15, -W * 0.36, top + 0.003))]
    for k in range(int(rng.integers(1, 3)) if style != "compact" else 0):
        controls.append(
            P.translate(
                P.cylinder(0.011, 0.008, 16),
                (-D * 0.1, W * (0.3 - 0.14 * k) * (1 if k == 0 else -1), top + 0.004),
            )
        )
    if style in ("dslr", "mirrorless", "rangefinder") and rng.uniform() < 0.7:
        shoe_z = top + (0.0 if style == "rangefinder" else H * 0.1)
        controls.append(
            P.translate(P.box((0.018, 0.02, 0.004)), (0, 0 if style == "dslr" else W * 0.05, shoe_z + 0.002))
        )
    if style != "compact" and rng.uniform() < 0.6:
        for s in (1, -1):
            controls.append(
                P.translate(
                    P.rotate(P.torus(0.005, 0.0015, major_segments=10, minor_segments=5), np.pi / 2, "x"),
                    (0, s * (W / 2 + 0.002), top - 0.01),
                )
            )
    parts.append(
        Part("controls", P.merge(controls + trim), dark if finish != "black" else draw_material(rng, "metal"))
    )
    return parts
