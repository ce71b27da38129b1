"""Washing machine: a tall box with a round porthole door on the front (+x) and a control panel
above it (front loader), or a lid on top and a raised control console at the back (top loader).

Variation: loading style, width, depth and height, corner rounding, door size, rim and height,
drawer, console height and knob count, display or none, feet, white / silver / graphite finish.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material

SIZE_RANGE = (0.82, 1.1)  # height in metres (to the top of a top loader's console)
SIZE_AXIS = "z"
SYMMETRY = Symmetry.none()

_GLASS = Material((0.12, 0.16, 0.2), roughness=0.05, metallic=0.2)
_DARK = Material((0.1, 0.1, 0.11), roughness=0.5)


def build(rng: np.random.Generator) -> list[Part]:
    w = rng.uniform(0.55, 0.7)
    d = rng.uniform(0.5, 0.7)
    h = rng.uniform(0.82, 0.92)
    finish = rng.choice(["white", "silver", "graphite"], p=[0.6, 0.25, 0.15])
    base = {"white": 0.93, "silver": 0.72, "graphite": 0.3}[finish] + rng.uniform(-0.03, 0.03)
    body_m = Material(
        (base, base, base * 1.01 if base < 0.99 else base),
        roughness=0.3,
        metallic=0.0 if finish == "white" else 0.5,
    )
    trim = Material(
        tuple(float(c) for c in np.full(3, 0.75 if finish == "graphite" else 0.55)),
        roughness=0.3,
        metallic=0.6,
    )
    foot_h = rng.uniform(0.01, 0.03)
    body = P.translate(
        P.rounded_box((d, w, h - foot_h), rng.uniform(0.005, 0.04), 2), (0, 0, foot_h + (h - foot_h) / 2)
    )
    feet = P.merge(
        [
            P.translate(P.cylinder(0.02, foot_h, 10), (sx * (d / 2 - 0.05), sy * (w / 2 - 0.05), foot_h / 2))
            for sx in (1, -1)
            for sy in (1, -1)
        ]
    )
    parts = [Part("body", body, body_m), Part("feet", feet, _DARK)]
    front = d / 2
    if rng.uniform() < 0.65:
        parts += _front_loader(rng, front, w, h, trim)
    else:
        parts += _top_loader(rng, d, w, h, trim, body_m)
    return parts


def _knobs(rng, count: int, y0: float, y1: float, r: float):
    ys = np.linspace(y0, y1, count)
    return [P.translate(P.rotate(P.cylinder(r, r * 0.8, 20), np.pi / 2, "y"), (0, y, 0)) for y in ys]


def _front_loader(rng, front: float, w: float, h: float, trim) -> list[Part]:
    panel_h = h * rng.uniform(0.12, 0.18)
    door_r = min(w * rng.uniform(0.3, 0.4), (h - panel_h) * 0.38)
    door_z = (h - panel_h) * rng.uniform(0.5, 0.58)
    door_y = 0.0 if rng.uniform() < 0.8 else -w * 0.03
    rim_t = door_r * rng.uniform(0.12, 0.22)
    rim = P.torus(door_r - rim_t, rim_t, major_segments=32, minor_segments=10)
    glass = P.scale(P.sphere(door_r - rim_t, 24), (1.0, 1.0, 0.25))
    orient = np.pi / 2

    def on_front(mesh, z=door_z, y=door_y, out=0.0):
        return P.translate(P.rotate(mesh, orient, "y"), (front + out, y, z))

    parts = [
        Part("door_rim", on_front(rim, out=rim_t * 0.3), trim),
        Part("door_glass", on_front(glass, out=rim_t * 0.3), _GLASS),
    ]
    # Control strip: a detergent drawer on the left (+y), a program knob, a display.
    z_panel = h - panel_h / 2
    strip = P.translate(P.box((0.01, w * 0.96, panel_h * 0.9)), (front, 0, z_panel))
    drawer = P.translate(
        P.rounded_box((0.014, w * rng.uniform(0.25, 0.35), panel_h * 0.7), 0.004, 1),
        (front + 0.004, w * 0.3, z_panel),
    )
    knob_r = panel_h * rng.uniform(0.25, 0.38)
    knobs = P.merge(_knobs(rng, int(rng.integers(1, 3)), -w * 0.05, -w * 0.35, knob_r))
    parts.append(
        Part(
            "panel",
            P.merge([strip, drawer]),
            trim if rng.uniform() < 0.4 else Material((0.85, 0.85, 0.86), roughness=0.4),
        )
    )
    parts.append(Part("knobs", P.translate(knobs, (front + 0.01 + knob_r * 0.4, 0, z_panel)), _DARK))
    if rng.uniform() < 0.7:
        disp = P.translate(P.box((0.004, w * 0.15, panel_h * 0.35)), (front + 0.007, w * 0.07, z_panel))
        parts.append(Part("display", disp, Material((0.1, 0.3, 0.35), roughness=0.1)))
    if rng.uniform() < 0.5:  # kickplate / filter hatch
        hatch = P.translate(P.box((0.006, w * 0.2, h * 0.06)), (front, -w * 0.3, h * 0.07))
        parts.append(Part("hatch", hatch, trim))
    return parts


def _top_loader(rng, d: float, w: float, h: float, trim, body_m) -> list[Part]:
    console_h = rng.uniform(0.1, 0.2)
    console_d = d * rng.uniform(0.15, 0.22)
    x_console = -d / 2 + console_d / 2
    prof = np.array(
        [
            (-console_d / 2, 0.0),
            (console_d / 2, 0.0),
            (console_d / 2 - console_h * 0.3, console_h),
            (-console_d / 2, console_h),
        ]
    )
    console = P.translate(P.rotate(P.extrude(prof, w), np.pi / 2, "x"), (x_console, 0, h))
    lid_d = d - console_d - 0.04
    lid_x = -d / 2 + console_d + 0.02 + lid_d / 2
    lid = P.translate(P.rounded_box((lid_d, w * 0.9, 0.02), 0.01, 2), (lid_x, 0, h + 0.01))
    parts = [
        Part("console", console, body_m if rng.uniform() < 0.5 else trim),
        Part("lid", lid, body_m if rng.uniform() < 0.6 else trim),
    ]
    if rng.uniform() < 0.5:
        window = P.translate(P.rounded_box((lid_d * 0.7, w * 0.6, 0.006), 0.02, 2), (lid_x, 0, h + 0.02))
        parts.append(Part("lid_window", window, _GLASS))
    else:
        grip = P.translate(P.box((0.03, w * 0.3, 0.012)), (lid_x + lid_d / 2 - 0.03, 0, h + 0.024))
        parts.append(Part("lid_grip", grip, trim))
    # Knobs on the sloped console face.
    tilt = np.arctan2(console_h * 0.3, console_h)
    knob_r = console_h * rng.uniform(0.2, 0.3)
    count = int(rng.integers(1, 4))
    knobs = P.merge(_knobs(rng, count, -w * 0.35, w * 0.35 if count > 1 else -w * 0.35, knob_r))
    knobs = P.rotate(knobs, -tilt, "y")
    parts.append(
        Part(
            "knobs",
            P.translate(
                knobs, (x_console + console_d / 2 - console_h * 0.15 + knob_r * 0.3, 0, h + console_h * 0.5)
            ),
            _DARK,
        )
    )
    if rng.uniform() < 0.6:
        disp = P.rotate(P.box((0.004, w * 0.2, console_h * 0.3)), -tilt, "y")
        parts.append(
            Part(
                "display",
                P.translate(
                    disp,
                    (
                        x_console + console_d / 2 - console_h * 0.15,
                        w * 0.05 if count > 1 else w * 0.1,
                        h + console_h * 0.5,
                    ),
                ),
                Material((0.1, 0.3, 0.35), roughness=0.1),
            )
        )
    return parts
