"""Train: one rail vehicle on bogies, the front (+x) towards the viewer: an electric locomotive
or multiple-unit cab (sloped nose, windscreen, pantograph on the roof), a high-speed power car
(long tapered nose), a diesel hood unit (cab and a narrower engine hood on a deck), a steam
locomotive (boiler, chimney, dome, cab, large driving wheels, cowcatcher) or a passenger car
(rounded roof, window band, doors, gangways).

Variation: style, length, body height, roof curve, nose length and rake, window band height,
door count, wheel size and axle count, pantograph or not, livery colours (car paint with a
contrasting stripe).
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (15.0, 25.0)  # length in metres (one locomotive or car)
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()

_GLASS = Material((0.06, 0.08, 0.11), roughness=0.05, metallic=0.2)
_DARK = Material((0.1, 0.1, 0.1), roughness=0.7, metallic=0.3)
_WIDTH = 3.0


def _section(width: float, z0: float, z1: float, roof: float, x: float) -> np.ndarray:
    """(N, 3) points of a cross-section at ``x``: straight sides from z0 to z1 - roof, then an
    elliptical roof of height ``roof``."""
    a = np.linspace(0.0, np.pi, 9)
    top = np.stack([np.full(9, x), width / 2 * np.cos(a), z1 - roof + roof * np.sin(a)], 1)
    bottom = np.array([(x, width / 2, z0), (x, -width / 2, z0)])
    return np.vstack([top, bottom])


def _bogies(xs, wheel_r: float, axles: int, spacing: float):
    """Bogie frames and wheels (as two meshes) centred at each x in ``xs``."""
    wheel = P.rotate(P.cylinder(wheel_r, 0.14, 16), np.pi / 2, "x")
    offsets, frames = [], []
    for xb in xs:
        ax = xb + spacing * (np.arange(axles) - (axles - 1) / 2)
        offsets += [(x, s * 0.75, wheel_r) for x in ax for s in (1, -1)]
        frames.append(P.translate(P.box((spacing * axles, 2.2, 0.45)), (xb, 0, wheel_r + 0.1)))
    return P.merge(frames), P.tile(wheel, offsets)


def build(rng: np.random.Generator) -> list[Part]:
    style = str(
        rng.choice(["electric", "highspeed", "diesel", "steam", "passenger"], p=[0.25, 0.15, 0.2, 0.15, 0.25])
    )
    length = {"electric": 18.0, "highspeed": 22.0, "diesel": 19.0, "steam": 16.0, "passenger": 24.0}[style]
    length *= rng.uniform(0.85, 1.1)
    paint = draw_material(rng, "car_paint", "solid")
    stripe = draw_material(rng, "car_paint", "solid")
    if style == "steam":
        return _steam(rng, length, paint)
    if style == "diesel":
        return _diesel(rng, length, paint, stripe)
    w = _WIDTH
    z0 = rng.uniform(1.0, 1.25)
    z1 = z0 + rng.uniform(2.8, 3.3)
    roof = rng.uniform(0.25, 0.6)
    xf, xr = length / 2, -length / 2
    wheel_r = rng.uniform(0.42, 0.55)
    parts = []
    if style == "passenger":
        body = P.convex_hull(np.vstack([_section(w, z0, z1, roof, xf), _section(w, z0, z1, roof, xr)]))
        band_z = z0 + (z1 - z0) * rng.uniform(0.45, 0.6)
        band_h = (z1 - z0) * rng.uniform(0.2, 0.3)
        windows = [P.translate(P.box((length * 0.78, w + 0.04, band_h)), (0, 0, band_z))]
        doors = int(rng.integers(1, 3))
        door_x = [xf - 1.5, xr + 1.5] if doors == 2 else [xf - 1.5]
        for x in door_x:
            windows.append(
                P.translate(
                    P.box((1.2, w + 0.06, (z1 - roof - z0) * 0.85)), (x, 0, z0 + (z1 - roof - z0) * 0.45)
                )
            )
        gangways = [
            P.translate(
                P.box((0.5, 1.4, (z1 - z0) * 0.85)), (s * (length / 2 + 0.2), 0, z0 + (z1 - z0) * 0.45)
            )
            for s in (1, -1)
        ]
        parts += [
            Part("body", body, paint),
            Part("windows", P.merge(windows), _GLASS),
            Part("gangways", P.merge(gangways), _DARK),
        ]
    else:
        nose = rng.uniform(2.0, 3.5) if style == "electric" else rng.uniform(5.0, 8.0)
        rake = rng.uniform(0.35, 0.6)
        tip_z = z0 + (z1 - z0) * (rng.uniform(0.25, 0.45) if style == "highspeed" else rng.uniform(0.3, 0.5))
        power = 1.6 if style == "highspeed" else 3.0

        def top_at(ti: float) -> float:  # roof height along the nose (0: its root, 1: the tip)
            return z1 - (z1 - tip_z) * (ti**power) ** rake

        stations = []
        for ti in np.linspace(0.0, 1.0, 6):  # the nose narrows and lowers towards the tip
            x = xf - nose + nose * ti
            top = top_at(ti)
            wid = w * (1.0 - (0.55 if style == "highspeed" else 0.12) * ti**power)
            stations.append(_section(wid, z0, max(top, z0 + 0.4), min(roof, (top - z0) * 0.8), x))
        stations.append(_section(w, z0, z1, roof, xr))
        body = P.convex_hull(np.vstack(stations))
        # Windscreen on the upper nose: a dark slab following the nose's slope.
        x_a, x_b = xf - nose * 0.75, xf - nose * 0.25
        z_a, z_b = top_at(0.25), top_at(0.75)
        slope = np.arctan2(z_a - z_b, x_b - x_a)
        screen_len = float(np.hypot(x_b - x_a, z_a - z_b))
        screen = P.rotate(P.box((screen_len, w * 0.7, 0.12)), slope, "y")
        screen = P.translate(screen, ((x_a + x_b) / 2 + 0.05, 0, (z_a + z_b) / 2 + 0.05))
        band_z = z0 + (z1 - z0) * rng.uniform(0.5, 0.65)
        side = P.translate(
            P.box((length - nose - 1.5, w + 0.04, (z1 - z0) * 0.18)),
            (xr + (length - nose) / 2 - 0.25, 0, band_z),
        )
        parts += [Part("body", body, paint), Part("windows", P.merge([screen, side]), _GLASS)]
        lights = [P.translate(P.box((0.1, 0.35, 0.2)), (xf + 0.02, s * w * 0.3, z0 + 0.45)) for s in (1, -1)]
        parts.append(Part("headlights", P.merge(lights), Material((1.0, 0.97, 0.85), roughness=0.1)))
    # Livery stripe along the lower body.
    sz = z0 + rng.uniform(0.25, 0.6)
    parts.append(
        Part(
            "stripe",
            P.translate(
                P.box((length * 0.85, w + 0.03, rng.uniform(0.15, 0.4))),
                (-length * 0.05 if style != "passenger" else 0, 0, sz),
            ),
            stripe,
        )
    )
    axles = 2 if rng.uniform() < 0.75 else 3
    spacing = wheel_r * 2.6
    frames, wheels = _bogies([xf - length * 0.2, xr + length * 0.2], wheel_r, axles, spacing)
    skirt = P.translate(P.box((length * 0.96, w * 0.95, 0.35)), (0, 0, z0 - 0.05))
    parts += [
        Part("bogies", P.merge([frames, skirt]), _DARK),
        Part("wheels", wheels, Material((0.3, 0.3, 0.3), metallic=0.9)),
    ]
    if style != "passenger" or rng.uniform() < 0.3:  # pantograph on the roof
        parts.append(Part("pantograph", _pantograph(rng, xr + length * 0.3, z1), _DARK))
    return parts


def _pantograph(rng, x: float, z: float):
    h = rng.uniform(0.9, 1.4)
    base = P.translate(P.box((1.6, 1.4, 0.15)), (x, 0, z + 0.08))
    knee = np.array([x - 0.9, 0, z + h * 0.5])
    arms = [P.rod((x + 0.6, s * 0.5, z + 0.15), knee + [0, s * 0.5, 0], 0.05, 6) for s in (1, -1)]
    arms += [P.rod(knee, (x + 0.2, 0, z + h), 0.05, 6)]
    head = P.translate(P.box((0.25, 1.9, 0.08)), (x + 0.2, 0, z + h))
    return P.merge([base, *arms, head])


def _diesel(rng, length: float, paint, stripe) -> list[Part]:
    w = _WIDTH
    deck = rng.uniform(1.4, 1.7)
    xf, xr = length / 2, -length / 2
    cab_l = rng.uniform(2.5, 3.5)
    cab_x = xf - rng.uniform(1.5, 3.0) - cab_l / 2
    cab_h = rng.uniform(2.8, 3.3)
    hood_h = cab_h * rng.uniform(0.7, 0.9)
    hood_w = w * rng.uniform(0.6, 0.75)
    parts = []
    deck_m = P.translate(P.box((length, w, 0.4)), (0, 0, deck - 0.2))
    cab = P.translate(P.rounded_box((cab_l, w * 0.98, cab_h), 0.2, 2), (cab_x, 0, deck + cab_h / 2))
    hood = P.translate(
        P.rounded_box((cab_x - cab_l / 2 - xr - 0.5, hood_w, hood_h), 0.25, 2),
        ((cab_x - cab_l / 2 + xr + 0.5) / 2, 0, deck + hood_h / 2),
    )
    nose = P.translate(
        P.rounded_box((xf - cab_x - cab_l / 2 - 0.2, hood_w, hood_h * 0.45), 0.2, 2),
        ((xf + cab_x + cab_l / 2 - 0.2) / 2, 0, deck + hood_h * 0.225),
    )
    parts.append(Part("body", P.merge([cab, hood, nose]), paint))
    screens = [P.translate(P.box((0.06, w * 0.8, cab_h * 0.25)), (cab_x + cab_l / 2, 0, deck + cab_h * 0.7))]
    screens += [P.translate(P.box((cab_l * 0.6, w + 0.02, cab_h * 0.22)), (cab_x, 0, deck + cab_h * 0.7))]
    parts.append(Part("windows", P.merge(screens), _GLASS))
    parts.append(Part("deck", deck_m, stripe))
    rails = [
        P.rod(
            (xr + 0.3, s * (w / 2 - 0.05), deck + 1.0),
            (cab_x - cab_l / 2, s * (w / 2 - 0.05), deck + 1.0),
            0.04,
            6,
        )
        for s in (1, -1)
    ]
    exhaust = P.translate(P.cylinder(0.2, 0.4, 10), ((cab_x + xr) / 2, 0, deck + hood_h + 0.15))
    parts.append(Part("fittings", P.merge(rails + [exhaust]), _DARK))
    wheel_r = rng.uniform(0.45, 0.55)
    axles = 3 if rng.uniform() < 0.5 else 2
    frames, wheels = _bogies([xf - length * 0.22, xr + length * 0.22], wheel_r, axles, wheel_r * 2.5)
    tank = P.translate(P.rounded_box((length * 0.25, w * 0.8, 0.7), 0.2, 2), (0, 0, deck - 0.6))
    parts += [
        Part("bogies", P.merge([frames, tank]), _DARK),
        Part("wheels", wheels, Material((0.3, 0.3, 0.3), metallic=0.9)),
    ]
    return parts


def _steam(rng, length: float, paint) -> list[Part]:
    xf, xr = length / 2, -length / 2
    deck = rng.uniform(1.5, 1.8)
    boiler_r = rng.uniform(0.8, 1.0)
    cab_l = rng.uniform(2.5, 3.5)
    boiler_l = length - cab_l - 1.5
    boiler_x = xr + cab_l + boiler_l / 2
    boiler_z = deck + boiler_r + 0.1
    black = Material((0.06, 0.06, 0.06), roughness=0.5, metallic=0.4)
    boiler = P.translate(
        P.rotate(P.cylinder(boiler_r, boiler_l, 24), np.pi / 2, "y"), (boiler_x, 0, boiler_z)
    )
    smokebox = P.translate(
        P.rotate(P.cylinder(boiler_r * 1.05, 1.2, 24), np.pi / 2, "y"), (xf - 1.5 - 0.6 + 0.6, 0, boiler_z)
    )
    chimney_h = rng.uniform(0.8, 1.3)
    chimney = P.translate(
        P.frustum(0.3, 0.4, chimney_h, 16), (xf - 1.3, 0, boiler_z + boiler_r + chimney_h / 2 - 0.1)
    )
    dome = P.translate(
        P.scale(P.sphere(0.5, 16), (1.0, 1.0, 0.8)),
        (boiler_x + rng.uniform(-1.0, 1.5), 0, boiler_z + boiler_r),
    )
    cab_h = rng.uniform(2.6, 3.0)
    cab = P.translate(P.box((cab_l, 2.9, cab_h)), (xr + cab_l / 2, 0, deck + cab_h / 2))
    roof = P.translate(
        P.rounded_box((cab_l + 0.4, 3.1, 0.2), 0.08, 2), (xr + cab_l / 2, 0, deck + cab_h + 0.05)
    )
    frame = P.translate(P.box((length, 2.6, 0.5)), (0, 0, deck - 0.25))
    catcher = P.convex_hull(
        np.array(
            [(xf + 0.5, y, 0.15) for y in (-0.1, 0.1)]
            + [(xf - 0.1, y, z) for y in (-1.1, 1.1) for z in (0.15, 0.9)]
        )
    )
    parts = [
        Part("boiler", P.merge([boiler, smokebox, chimney, dome]), black if rng.uniform() < 0.6 else paint),
        Part("cab", P.merge([cab, roof]), paint),
        Part("frame", P.merge([frame, catcher]), Material((0.55, 0.08, 0.06), roughness=0.6)),
        Part(
            "windows",
            P.translate(P.box((cab_l * 0.4, 2.94, cab_h * 0.25)), (xr + cab_l * 0.5, 0, deck + cab_h * 0.7)),
            _GLASS,
        ),
    ]
    drive_r = rng.uniform(0.7, 0.95)
    count = int(rng.integers(2, 5))
    wheel = P.rotate(P.cylinder(drive_r, 0.15, 20), np.pi / 2, "x")
    xs = xr + cab_l * 0.6 + drive_r * 2.2 * np.arange(count)
    drivers = P.tile(wheel, [(x, s * 1.3, drive_r) for x in xs for s in (1, -1)])
    lead = P.rotate(P.cylinder(0.45, 0.15, 14), np.pi / 2, "x")
    leads = P.tile(
        lead,
        [
            (x, s * 1.3, 0.45)
            for x in (xs[-1] + drive_r + 0.9, xs[-1] + drive_r + 2.0)[: int(rng.integers(1, 3))]
            for s in (1, -1)
        ],
    )
    rods = [
        P.translate(P.box((xs[-1] - xs[0] + 0.3, 0.08, 0.15)), ((xs[0] + xs[-1]) / 2, s * 1.4, drive_r * 0.8))
        for s in (1, -1)
    ]
    parts.append(
        Part(
            "wheels",
            P.merge([drivers, leads]),
            Material((0.6, 0.07, 0.05), roughness=0.5) if rng.uniform() < 0.5 else black,
        )
    )
    parts.append(Part("rods", P.merge(rods), Material((0.75, 0.75, 0.75), metallic=1.0, roughness=0.2)))
    lamp = P.translate(
        P.rotate(P.cylinder(0.25, 0.3, 12), np.pi / 2, "y"), (xf - 0.9, 0, boiler_z + boiler_r * 0.7)
    )
    parts.append(Part("headlight", lamp, Material((1.0, 0.97, 0.85), roughness=0.1)))
    return parts
