"""Motorcycle: two wheels, a raked front fork up to a handlebar, a tank, a seat, an engine in
the frame, an exhaust and fenders; the front is +x.

Variation: style (sport bike with a fairing, a windscreen, clip-ons and a high tail; cruiser
with a long wheelbase, big rake, low seat, high wide bars, fat rear tyre; dirt bike with tall
thin wheels, high fenders, a narrow seat and a number plate), wheel size and tyre width,
wheelbase, rake, seat height, tank shape, engine block and cylinders, one or two exhausts.
"""

from __future__ import annotations

import numpy as np
import trimesh

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (1.8, 2.5)  # length in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()

_CHROME = Material((0.8, 0.8, 0.82), roughness=0.15, metallic=1.0)
_DARK = Material((0.12, 0.12, 0.13), roughness=0.5, metallic=0.4)


def _wheel(radius: float, tyre: float, spokes: bool):
    a = np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False)  # a torus, lathed (faster than a swept ring)
    tread = P.lathe(
        np.stack([radius - tyre / 2 + tyre / 2 * np.cos(a), tyre / 2 * np.sin(a)], 1),
        28,
        closed=True,
        crease=np.pi,
    )
    rim = P.cylinder(radius - tyre * 0.9, tyre * 0.3, 24, inner_radius=radius - tyre * 1.1)
    hub = P.cylinder(radius * 0.15, tyre * 0.9, 12)
    pieces = [hub, rim]
    if spokes:
        spoke = P.box((2 * (radius - tyre), tyre * 0.12, tyre * 0.12))  # two spokes across the hub
        pieces += [P.rotate(spoke, np.pi * k / 3, "z") for k in range(3)]

    def up(mesh: trimesh.Trimesh) -> trimesh.Trimesh:  # axis z -> y
        return P.rotate(mesh, np.pi / 2, "x")

    return up(tread), up(P.merge(pieces))


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["sport", "cruiser", "dirt"], p=[0.35, 0.35, 0.3]))
    r = {"sport": 0.3, "cruiser": 0.32, "dirt": 0.36}[style] * rng.uniform(0.93, 1.07)
    tyre_f = r * {"sport": 0.36, "cruiser": 0.4, "dirt": 0.25}[style]
    tyre_r = tyre_f * (rng.uniform(1.2, 1.5) if style != "dirt" else 1.1)
    base = {"sport": 1.4, "cruiser": 1.65, "dirt": 1.45}[style] * rng.uniform(0.95, 1.07)
    rake = np.radians({"sport": 24, "cruiser": 32, "dirt": 27}[style] + rng.uniform(-3, 3))
    seat_z = {"sport": 0.82, "cruiser": 0.68, "dirt": 0.93}[style] * rng.uniform(0.95, 1.05)
    paint = draw_material(rng, "car_paint")
    xr, xf = -base / 2, base / 2
    rubber = draw_material(rng, "rubber")
    parts, rims = [], []
    spokes = style != "sport" or rng.uniform() < 0.3
    for name, x, tyre in (("wheel_front", xf, tyre_f), ("wheel_rear", xr, tyre_r)):
        tread, rim = _wheel(r, tyre, spokes)
        parts.append(Part(name, P.translate(tread, (x, 0, r)), rubber))
        rims.append(P.translate(rim, (x, 0, r)))
    parts.append(Part("rims", P.merge(rims), _CHROME if style != "sport" else _DARK))
    # Fork: two tubes from the front axle up and back along the rake to the steering head.
    fork_len = {"sport": 0.75, "cruiser": 0.95, "dirt": 0.95}[style] * rng.uniform(0.95, 1.05)
    direction = np.array([-np.sin(rake), 0.0, np.cos(rake)])
    head = np.array([xf, 0.0, r]) + fork_len * direction
    fork = [P.rod((xf, s * tyre_f * 0.9, r), head + [0, s * tyre_f * 0.9, 0], 0.022, 10) for s in (1, -1)]
    bar_h = {"sport": 0.0, "cruiser": rng.uniform(0.15, 0.3), "dirt": rng.uniform(0.08, 0.15)}[style]
    bar_w = {"sport": 0.32, "cruiser": rng.uniform(0.38, 0.48), "dirt": 0.42}[style]
    bar_x = head[0] - (0.12 if style == "cruiser" else 0.05)
    bars = [P.rod(head, (bar_x, 0, head[2] + bar_h), 0.014, 8)]
    bars.append(
        P.sweep(
            np.array(
                [
                    (bar_x - 0.05, -bar_w, head[2] + bar_h + 0.02),
                    (bar_x, -bar_w * 0.5, head[2] + bar_h),
                    (bar_x, bar_w * 0.5, head[2] + bar_h),
                    (bar_x - 0.05, bar_w, head[2] + bar_h + 0.02),
                ]
            ),
            0.012,
            8,
        )
    )
    grips = [
        P.translate(
            P.rotate(P.cylinder(0.018, 0.1, 10), np.pi / 2, "x"),
            (bar_x - 0.05, s * bar_w, head[2] + bar_h + 0.02),
        )
        for s in (1, -1)
    ]
    parts.append(Part("fork", P.merge(fork), _CHROME if style == "cruiser" else _DARK))
    parts.append(Part("handlebar", P.merge(bars), _CHROME if style == "cruiser" else _DARK))
    parts.append(Part("grips", P.merge(grips), rubber))
    # Frame: from the steering head down to the swingarm pivot and back to the rear axle.
    pivot = np.array([xr + base * 0.38, 0.0, r * 1.05])
    frame = [
        P.rod(head, pivot + [0.1, 0, 0.12], 0.025, 8),
        P.rod(head - [0, 0, 0.1], pivot + [0.15, 0, -0.1], 0.02, 8),
    ]
    frame += [P.rod(pivot + [0, s * tyre_r * 0.8, 0], (xr, s * tyre_r * 0.8, r), 0.02, 8) for s in (1, -1)]
    frame.append(P.rod(pivot + [0, 0, 0.15], (xr + 0.1, 0, seat_z - 0.05), 0.018, 8))
    parts.append(Part("frame", P.merge(frame), _DARK if rng.uniform() < 0.6 else paint))
    # Engine block with cylinders between the wheels.
    ex = head[0] * 0.35 + pivot[0] * 0.65
    eng_w = rng.uniform(0.25, 0.35)
    engine = [P.translate(P.rounded_box((0.36, eng_w, 0.26), 0.04, 2), (ex, 0, r * 0.95))]
    if style == "cruiser":  # a V-twin
        for a in (-0.5, 0.5):
            cyl = P.align(P.cylinder(0.075, 0.26, 14), (np.sin(a), 0, np.cos(a)))
            engine.append(P.translate(cyl, (ex + np.sin(a) * 0.16, 0, r * 0.95 + 0.18)))
    else:
        engine.append(
            P.translate(
                P.rotate(P.rounded_box((0.18, eng_w * 0.8, 0.2), 0.03, 2), -0.3, "y"),
                (ex + 0.08, 0, r * 0.95 + 0.18),
            )
        )
    parts.append(
        Part("engine", P.merge(engine), _CHROME if style == "cruiser" and rng.uniform() < 0.5 else _DARK)
    )
    # Tank and seat.
    tank_l = rng.uniform(0.45, 0.6)
    tank_x = head[0] - tank_l / 2 - 0.05
    tank_z = seat_z + (0.1 if style != "cruiser" else 0.12)
    tank = P.translate(
        P.scale(P.sphere(1.0, 16), (tank_l / 2, rng.uniform(0.14, 0.2), rng.uniform(0.1, 0.15))),
        (tank_x, 0, tank_z),
    )
    seat_l = {"sport": 0.45, "cruiser": 0.55, "dirt": 0.7}[style] * rng.uniform(0.9, 1.1)
    seat_x = tank_x - tank_l / 2 - seat_l / 2 + 0.1
    seat_w = {"sport": 0.26, "cruiser": 0.34, "dirt": 0.18}[style]
    seat = P.translate(P.rounded_box((seat_l, seat_w, 0.08), 0.035, 2), (seat_x, 0, seat_z))
    body = [tank]
    if style == "sport":  # fairing around the front and a windscreen, a tail cowl
        fairing = P.convex_hull(
            np.concatenate(
                [
                    P.ellipsoid((0.3, 0.22, 0.2), 12).vertices + [head[0] + 0.05, 0, head[2] - 0.12],
                    P.ellipsoid((0.3, 0.2, 0.15), 12).vertices + [ex + 0.05, 0, r * 1.15],
                ]
            )
        )
        body.append(fairing)
        tail = P.convex_hull(
            np.array(
                [
                    (seat_x - seat_l / 2 - 0.25, 0, seat_z + 0.12),
                    (seat_x - seat_l / 2 - 0.25, 0, seat_z + 0.06),
                ]
                + [(seat_x, s * 0.12, z) for s in (1, -1) for z in (seat_z - 0.1, seat_z)]
            )
        )
        body.append(tail)
        screen = P.translate(
            P.rotate(P.scale(P.sphere(1.0, 12), (0.12, 0.15, 0.02)), -np.pi / 2 + rake + 0.35, "y"),
            head + [0.12, 0, 0.1],
        )
        parts.append(Part("windscreen", screen, Material((0.3, 0.35, 0.4), roughness=0.05)))
    # Fenders: torus arcs over the wheels.
    fenders = []
    for x, tyre, lift, arc0, arc1 in (
        (xf, tyre_f, 0.03 if style != "dirt" else 0.15, 0.25, 2.2),
        (xr, tyre_r, 0.04, 1.3, 2.9 if style != "sport" else 2.2),
    ):
        fender = P.torus(r + lift, tyre * 0.6, arc=arc1 - arc0, major_segments=16, minor_segments=6)
        fender = P.scale(fender, (1.0, 1.0, 0.35))
        fender = P.rotate(P.rotate(fender, arc0, "z"), np.pi / 2, "x")
        fenders.append(P.translate(fender, (x, 0, r)))
    body += fenders
    if style == "dirt":
        body.append(
            P.translate(P.box((0.02, 0.22, 0.18)), (head[0] + 0.05, 0, head[2] - 0.1))
        )  # number plate
    parts.append(Part("bodywork", P.merge(body), paint))
    parts.append(
        Part(
            "seat",
            seat,
            Material((0.08, 0.07, 0.07), roughness=0.7)
            if rng.uniform() < 0.8
            else draw_material(rng, "fabric"),
        )
    )
    # Exhaust: from the engine along the side to the rear.
    pipes = []
    sides = (-1.0,) if rng.uniform() < 0.6 else (-1.0, 1.0)
    for s in sides:
        y = s * (eng_w / 2 + 0.05)
        z_end = r * (0.8 if style == "cruiser" else 1.2 if style == "sport" else 1.6)
        path = np.array(
            [
                (ex + 0.15, y * 0.6, r * 0.8),
                (ex, y, r * 0.45),
                (pivot[0] - 0.1, y, r * 0.6),
                (xr + 0.05, y * 1.3, z_end),
            ]
        )
        pipes.append(P.sweep(path, 0.03, 10))
        pipes.append(
            P.translate(
                P.align(P.cylinder(0.05, 0.35, 14), path[-1] - path[-2]),
                path[-1] - (path[-1] - path[-2]) / np.linalg.norm(path[-1] - path[-2]) * 0.1,
            )
        )
    parts.append(Part("exhaust", P.merge(pipes), _CHROME))
    light = P.translate(
        P.rotate(P.cylinder(0.07 if style == "cruiser" else 0.05, 0.05, 16), np.pi / 2, "y"),
        head + [0.12 if style == "sport" else 0.06, 0, -0.05],
    )
    parts.append(Part("headlight", light, Material((1.0, 0.97, 0.85), roughness=0.1)))
    return parts
