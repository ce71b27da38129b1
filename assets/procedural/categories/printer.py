"""Printer: a boxy body with a paper output slot and tray at the front (+x), a control panel,
and a paper feed: a sloped rear tray with a sheet (inkjet), a front cassette (laser), and on
all-in-ones a scanner lid with an optional document feeder.

Variation: style, body proportions and corner rounding, output tray length, panel position
and size (buttons, small screen), rear tray angle, scanner lid thickness, feeder, colours
(office white / grey / black bodies with a darker trim).
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material

SIZE_RANGE = (0.38, 0.6)  # width (y) in metres
SIZE_AXIS = "y"
SYMMETRY = Symmetry.none()

_PAPER = Material((0.97, 0.97, 0.95), roughness=0.9)
_SLOT = Material((0.05, 0.05, 0.05), roughness=0.8)


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["inkjet", "laser", "aio"], p=[0.35, 0.3, 0.35]))
    w = 0.45
    d = w * rng.uniform(0.6, 0.9)
    h = (
        w
        * {"inkjet": rng.uniform(0.3, 0.4), "laser": rng.uniform(0.55, 0.8), "aio": rng.uniform(0.4, 0.55)}[
            style
        ]
    )
    grey = rng.choice([0.92, 0.8, 0.55, 0.15])
    body_m = Material(
        tuple(float(c) for c in np.clip(np.full(3, grey) + rng.uniform(-0.03, 0.03, 3), 0, 1)),
        roughness=float(rng.uniform(0.4, 0.7)),
    )
    trim_v = 0.2 if grey > 0.5 else 0.45
    trim = Material((trim_v, trim_v, trim_v + 0.02), roughness=0.6)
    body = P.translate(P.rounded_box((d, w, h), rng.uniform(0.005, 0.04), 2), (0, 0, h / 2))
    parts = [Part("body", body, body_m)]

    slot_z = h * (rng.uniform(0.3, 0.5) if style != "laser" else rng.uniform(0.55, 0.7))
    slot_w = w * rng.uniform(0.55, 0.75)
    slot = P.translate(P.box((0.006, slot_w, h * 0.08)), (d / 2, 0, slot_z))
    parts.append(Part("slot", slot, _SLOT))
    tray_l = d * rng.uniform(0.25, 0.55)
    tray = P.translate(
        P.box((tray_l, slot_w * 0.95, 0.006)), (d / 2 + tray_l / 2 - 0.01, 0, slot_z - h * 0.05)
    )
    lip = P.translate(
        P.box((0.006, slot_w * 0.95, 0.02)), (d / 2 + tray_l - 0.013, 0, slot_z - h * 0.05 + 0.01)
    )
    parts.append(Part("output_tray", P.merge([tray, lip]), trim))

    # Control panel: a strip on the front-top edge, tilted towards the user, on the +y side.
    pw, pd = w * rng.uniform(0.2, 0.4), d * rng.uniform(0.12, 0.2)
    py = w / 2 - pw / 2 - w * 0.05 if rng.uniform() < 0.7 else 0.0
    panel = P.rotate(P.box((pd, pw, 0.01)), 0.35, "y")
    screen = P.rotate(P.translate(P.box((pd * 0.6, pw * 0.4, 0.003)), (0, -pw * 0.2, 0.006)), 0.35, "y")
    btns = [P.translate(P.cylinder(pd * 0.1, 0.006, 10), (0, pw * (0.1 + 0.13 * k), 0.005)) for k in range(3)]
    btns = P.rotate(P.merge(btns), 0.35, "y")
    at = np.array([d / 2 - pd / 2, py, h + 0.003])
    parts.append(Part("panel", P.translate(panel, at), trim))
    parts.append(
        Part(
            "panel_screen",
            P.translate(P.merge([screen, btns]), at),
            Material((0.2, 0.45, 0.6), roughness=0.2),
        )
    )

    if style == "inkjet":  # sloped rear paper tray with a sheet in it
        angle = np.radians(rng.uniform(55.0, 75.0))
        tray_h = h * rng.uniform(0.9, 1.5)
        back = P.box((0.006, w * 0.7, tray_h))
        back = P.rotate(P.translate(back, (0, 0, tray_h / 2)), -(np.pi / 2 - angle), "y")
        sheet = P.box((0.002, w * 0.47, tray_h * 0.8))
        sheet = P.rotate(P.translate(sheet, (0.006, 0, tray_h * 0.4)), -(np.pi / 2 - angle), "y")
        pivot = (-d / 2 + 0.03, 0, h - 0.01)
        parts.append(Part("paper_support", P.translate(back, pivot), trim))
        parts.append(Part("paper", P.translate(sheet, pivot), _PAPER))
    else:  # front cassette drawer
        cas_h = h * rng.uniform(0.15, 0.25)
        cassette = P.translate(
            P.rounded_box((0.015, w * 0.9, cas_h), 0.004, 1), (d / 2 + 0.004, 0, cas_h / 2 + 0.01)
        )
        handle = P.translate(P.box((0.012, w * 0.2, cas_h * 0.2)), (d / 2 + 0.014, 0, cas_h * 0.7))
        parts.append(Part("cassette", P.merge([cassette, handle]), trim if rng.uniform() < 0.5 else body_m))
        if style == "laser":  # top output recess
            recess = P.translate(P.box((d * 0.45, w * 0.6, 0.004)), (-d * 0.05, 0, h + 0.001))
            parts.append(Part("top_output", recess, _SLOT))
    if style == "aio":  # scanner lid, maybe a document feeder on it
        lid_t = h * rng.uniform(0.06, 0.12)
        lid = P.translate(P.rounded_box((d * 0.95, w * 0.98, lid_t), 0.01, 2), (-d * 0.02, 0, h + lid_t / 2))
        parts.append(Part("scanner_lid", lid, body_m))
        if rng.uniform() < 0.5:
            adf_h = h * rng.uniform(0.12, 0.2)
            adf = P.convex_hull(
                np.array(
                    [
                        (x, y, z)
                        for x in (-d * 0.45, d * 0.3)
                        for y in (-w * 0.4, w * 0.15)
                        for z in (h + lid_t, h + lid_t + (adf_h if x < 0 else adf_h * 0.4))
                    ]
                )
            )
            parts.append(Part("feeder", adf, trim))
    return parts
