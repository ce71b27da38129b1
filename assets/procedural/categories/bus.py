"""Bus: a long rounded body (front at +x), bands of side windows, a windscreen, 2 or 3 axles.

Variation: style (low-floor city bus with a flat front and big windscreen, coach with a raked
windscreen and high floor, school bus with a hood in front of the cab, double-decker with two
window bands); length-to-height ratio, number of axles, window height and split into panes,
doors on the right side, roof units, two-tone or solid paint.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (9.0, 14.0)  # length in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()

_LENGTH = 12.0


def build(rng: np.random.Generator) -> list[Part]:
    L = _LENGTH
    style = str(rng.choice(["city", "coach", "school", "double"], p=[0.35, 0.25, 0.2, 0.2]))
    W = rng.uniform(2.4, 2.6)
    H = {"city": (2.9, 3.2), "coach": (3.3, 3.7), "school": (2.9, 3.2), "double": (4.2, 4.5)}[style]
    H = rng.uniform(*H)
    clear = rng.uniform(0.25, 0.4)
    wheel_r = rng.uniform(0.48, 0.55)
    hood = rng.uniform(1.2, 1.6) if style == "school" else 0.0
    x_front, x_rear = L / 2.0, -L / 2.0
    x_cab = x_front - hood  # front face of the passenger box

    # Body: side profile with a rounded roof edge and, for coaches, a raked windscreen.
    rake = rng.uniform(0.3, 0.8) if style == "coach" else rng.uniform(0.0, 0.12)
    r_top = rng.uniform(0.15, 0.45)
    z0, z1 = clear, clear + H
    profile = [(x_rear + 0.15, z0), (x_cab - 0.1, z0), (x_cab, z0 + 0.2), (x_cab, z1 - 1.2 * H / 3.0)]
    profile += [(x_cab - rake, z1 - r_top), (x_cab - rake - r_top, z1), (x_rear + r_top, z1)]
    profile += [(x_rear, z1 - r_top), (x_rear, z0 + 0.15)]
    body = P.rotate(P.extrude(np.asarray(profile), W), np.pi / 2.0, "x")
    paint_pieces = [body]
    if hood > 0:
        hood_h = H * rng.uniform(0.3, 0.38)
        nose = P.rounded_box((hood + 0.3, W * 0.8, hood_h), 0.15, 2)
        paint_pieces.append(P.translate(nose, (x_front - hood / 2.0, 0, z0 + hood_h / 2.0 + 0.1)))

    # Side windows: one band (two for a double-decker), split into panes by narrow pillars.
    glass = draw_material(rng, "glass")
    belt = z0 + H * (rng.uniform(0.3, 0.38) if style != "coach" else rng.uniform(0.42, 0.5))
    bands = [(belt, z1 - r_top - 0.15)]
    if style == "double":
        mid = z0 + H * 0.52
        bands = [(z0 + H * 0.22, mid - 0.25), (mid + 0.15, z1 - r_top - 0.1)]
    panes = int(rng.integers(4, 9))
    x_win0, x_win1 = x_rear + rng.uniform(0.3, 0.8), x_cab - rake - rng.uniform(0.9, 1.6)
    edges = np.linspace(x_win0, x_win1, panes + 1)
    gap = rng.uniform(0.08, 0.25)
    windows = []
    for lo, hi in bands:
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            for s in (1, -1):
                windows.append(
                    P.translate(P.box((b - a - gap, 0.06, hi - lo)), ((a + b) / 2, s * W / 2, (lo + hi) / 2))
                )
    # Windscreen over the front face (follows the rake with a sheared box).
    ws_lo = z1 - 1.2 * H / 3.0 if style != "double" else z0 + H * 0.22
    ws_lo = min(ws_lo, belt) if style == "city" else ws_lo
    ws = P.box((0.06, W * 0.9, z1 - r_top - 0.1 - ws_lo))
    shear = np.eye(4)
    shear[0, 2] = -rake / max(z1 - r_top - (z1 - 1.2 * H / 3.0), 1e-3)
    ws = P.transform(P.translate(ws, (0, 0, (z1 - r_top - 0.1 - ws_lo) / 2)), shear)
    windows.append(P.translate(ws, (x_cab + 0.02, 0, ws_lo)))
    if style == "double":
        windows.append(
            P.translate(
                P.box((0.06, W * 0.9, bands[1][1] - bands[1][0])), (x_cab + 0.02, 0, sum(bands[1]) / 2)
            )
        )
    # Doors on the right side (-y): one at the front, maybe one in the middle.
    doors = []
    door_w = rng.uniform(1.0, 1.3)
    door_x = [x_cab - 0.3 - door_w / 2.0]
    if style in ("city", "double") and rng.uniform() < 0.8:
        door_x.append(rng.uniform(-0.5, 0.8))
    for dx in door_x:
        doors.append(
            P.translate(
                P.box((door_w, 0.08, z1 - z0 - r_top - 0.5)), (dx, -W / 2, (z0 + z1 - r_top) / 2 + 0.05)
            )
        )

    # Wheels: 2 axles, or 3 (a tag axle) on long coaches.
    axles = [x_front - hood - rng.uniform(1.8, 2.6) + hood * 0.9, x_rear + rng.uniform(2.5, 3.5)]
    if style == "coach" and rng.uniform() < 0.5:
        axles.append(axles[1] - 1.4)
    tyre_w = rng.uniform(0.28, 0.35)
    tyre = P.rotate(P.cylinder(wheel_r, tyre_w, 20), np.pi / 2.0, "x")
    hub = P.rotate(P.cylinder(wheel_r * 0.55, tyre_w + 0.02, 16), np.pi / 2.0, "x")
    tyres, hubs = [], []
    for ax in axles:
        for s in (1, -1):
            c = (ax, s * (W / 2 - tyre_w / 2 + 0.03), wheel_r)
            tyres.append(P.translate(tyre, c))
            hubs.append(P.translate(hub, c))

    paint = draw_material(rng, "car_paint")
    if style == "school":
        paint = Material((0.96, 0.72, 0.05), roughness=0.3)
    parts = [
        Part("body", P.merge(paint_pieces), paint),
        Part("windows", P.merge(windows), glass),
        Part("doors", P.merge(doors), draw_material(rng, "glass")),
        Part("tyres", P.merge(tyres), draw_material(rng, "rubber")),
        Part("hubs", P.merge(hubs), draw_material(rng, "metal")),
    ]
    # Skirt stripe or bumper, lights, and sometimes a roof unit.
    bumper = P.rounded_box((0.25, W * 1.01, 0.35), 0.08, 2)
    bumpers = [P.translate(bumper, (x_front, 0, z0 + 0.2)), P.translate(bumper, (x_rear, 0, z0 + 0.2))]
    parts.append(Part("bumpers", P.merge(bumpers), draw_material(rng, "rubber")))
    if rng.uniform() < 0.6:
        stripe = P.box((L * 0.96 - hood, W * 1.01, H * rng.uniform(0.05, 0.12)))
        z_s = belt - H * rng.uniform(0.04, 0.12)
        parts.append(
            Part(
                "stripe",
                P.translate(stripe, (x_rear + (L - hood) / 2, 0, z_s)),
                draw_material(rng, "car_paint"),
            )
        )
    lights = [
        P.translate(P.box((0.06, 0.35, 0.2)), (x_front + 0.01, s * (W / 2 - 0.3), z0 + 0.6)) for s in (1, -1)
    ]
    parts.append(Part("lights", P.merge(lights), Material((1.0, 0.97, 0.85), roughness=0.2)))
    if style != "school" and rng.uniform() < 0.6:
        unit = P.rounded_box((rng.uniform(1.5, 3.5), W * 0.7, 0.3), 0.1, 2)
        parts.append(
            Part(
                "roof_unit",
                P.translate(unit, (rng.uniform(-2.0, 1.0), 0, z1 + 0.12)),
                draw_material(rng, "plastic"),
            )
        )
    return parts
