"""Car: a lower body and a glass cabin extruded from side profiles, a roof, four wheels, lights.

Front is +x. Variants set the proportions: sedan (three boxes: hood, cabin, trunk), hatchback
(cabin to the rear, short tail), SUV (tall body, big wheels, upright tail), van (cabin over
almost the whole length, short nose) and pickup (short cabin, open bed). Within a variant the
length-to-width and height ratios, wheel size and track, overhangs, hood slope, windscreen and
rear window rake, bumpers and colours vary.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (3.5, 5.0)  # length in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()

_LENGTH = 4.5  # nominal build length; the library rescales to SIZE_RANGE

# Per variant, as fractions of the length: body (belt-line) height, cabin height, ground
# clearance, wheel radius; cabin corners measured from the rear: bottom-rear, top-rear,
# top-front, bottom-front (the windscreen base).
_VARIANTS = {
    "sedan": dict(body=0.165, cabin=0.12, clear=0.033, wheel=0.07, cab=(0.16, 0.3, 0.6, 0.72)),
    "hatchback": dict(body=0.17, cabin=0.125, clear=0.035, wheel=0.07, cab=(0.02, 0.1, 0.58, 0.7)),
    "suv": dict(body=0.2, cabin=0.14, clear=0.05, wheel=0.08, cab=(0.02, 0.04, 0.64, 0.74)),
    "van": dict(body=0.19, cabin=0.2, clear=0.04, wheel=0.068, cab=(0.0, 0.01, 0.8, 0.9)),
    "pickup": dict(body=0.19, cabin=0.14, clear=0.05, wheel=0.08, cab=(0.36, 0.38, 0.6, 0.7)),
}


def build(rng: np.random.Generator) -> list[Part]:
    variant = str(rng.choice(list(_VARIANTS), p=[0.3, 0.2, 0.25, 0.12, 0.13]))
    v = _VARIANTS[variant]
    L = _LENGTH

    def jitter(value: float, spread: float = 0.12) -> float:
        return value * rng.uniform(1.0 - spread, 1.0 + spread)

    W = L * rng.uniform(0.38, 0.44)
    clear, body_h, cabin_h = L * jitter(v["clear"]), L * jitter(v["body"]), L * jitter(v["cabin"])
    wheel_r = L * jitter(v["wheel"], 0.1)
    z0, z_belt = clear, clear + body_h

    def x(fraction: float) -> float:  # fraction of the length from the rear -> x
        return -L / 2.0 + fraction * L

    # Wheels: wheelbase and track first, the body's arches need them.
    rear_overhang = rng.uniform(0.14, 0.22)
    wheelbase = rng.uniform(0.56, 0.64)
    tyre_w = W * rng.uniform(0.1, 0.14)
    track_y = W / 2.0 - tyre_w * rng.uniform(0.2, 0.45)
    axles = {"r": x(rear_overhang), "f": x(rear_overhang + wheelbase)}

    # Lower body: side profile in (x, z), beveled corners, wheel arches, the hood dropping
    # towards the nose.
    nose_drop = body_h * rng.uniform(0.1, 0.3)
    tail_drop = body_h * rng.uniform(0.0, 0.15)
    bevel = body_h * rng.uniform(0.12, 0.3)
    arch = wheel_r * rng.uniform(1.06, 1.15)
    bottom = [(x(0.0) + bevel, z0)]
    for ax in (axles["r"], axles["f"]):
        bottom += _arch(ax, wheel_r, arch, z0)
    profile = bottom + [
        (x(1.0) - bevel, z0),
        (x(1.0), z0 + bevel),
        (x(1.0), z_belt - nose_drop - bevel * 0.5),
        (x(1.0) - bevel, z_belt - nose_drop),
        (x(v["cab"][3]), z_belt),
        (x(v["cab"][0]), z_belt),
        (x(0.0) + bevel * 0.5, z_belt - tail_drop),
        (x(0.0), z_belt - tail_drop - bevel * 0.5),
        (x(0.0), z0 + bevel),
    ]
    body = _side_extrusion(profile, W)

    # Cabin: glass, a trapezoid on the belt line, slightly narrower than the body.
    rake_front = rng.uniform(-0.03, 0.03)
    rake_rear = rng.uniform(-0.02, 0.04)
    cb, ct_r, ct_f, cf = v["cab"]
    cab_w = W * rng.uniform(0.84, 0.92)
    z_roof = z_belt + cabin_h
    cabin_profile = [
        (x(cb), z_belt - 0.02),
        (x(cf + rake_front), z_belt - 0.02),
        (x(ct_f), z_roof),
        (x(ct_r + rake_rear), z_roof),
    ]
    cabin = _side_extrusion(cabin_profile, cab_w)
    roof_len = x(ct_f) - x(ct_r + rake_rear)
    roof = P.translate(
        P.rounded_box((roof_len + 0.04, cab_w + 0.02, 0.05), 0.02, 2),
        ((x(ct_f) + x(ct_r + rake_rear)) / 2.0, 0.0, z_roof),
    )
    parts_paint = [body, roof]
    if variant == "pickup":  # bed walls behind the cabin
        wall = 0.05
        bed = [
            P.translate(
                P.box((x(cb) - x(0.02), wall, 0.35)),
                ((x(cb) + x(0.02)) / 2.0, s * (W / 2.0 - wall), z_belt + 0.15),
            )
            for s in (1, -1)
        ]
        bed.append(P.translate(P.box((wall, W, 0.35)), (x(0.02), 0.0, z_belt + 0.15)))
        parts_paint += bed

    # Wheels: tyres (tori around a disc) and metal hubs.
    tube = tyre_w / 2.0
    hub_r = wheel_r * rng.uniform(0.45, 0.7)
    tyre = P.merge(
        [
            P.torus(wheel_r - tube, tube, major_segments=28, minor_segments=10),
            P.cylinder(wheel_r - tube, tyre_w * 0.9, 28),
        ]
    )
    tyre = P.rotate(tyre, np.pi / 2.0, "x")  # axis z -> y
    hub = P.rotate(P.cylinder(hub_r, tyre_w * 1.02, 20), np.pi / 2.0, "x")
    rubber = draw_material(rng, "rubber")
    paint = draw_material(rng, "car_paint")
    parts = [Part("body", P.merge(parts_paint), paint), Part("cabin", cabin, draw_material(rng, "glass"))]
    hubs = []
    for axle, ax in axles.items():
        for side, sy in (("l", 1.0), ("r", -1.0)):
            centre = (ax, sy * track_y, wheel_r)
            parts.append(Part(f"wheel_{axle}{side}", P.translate(tyre, centre), rubber))
            hubs.append(P.translate(hub, centre))
    parts.append(Part("hubs", P.merge(hubs), draw_material(rng, "metal")))

    # Lights and bumpers.
    light_h, light_w = body_h * rng.uniform(0.12, 0.22), W * rng.uniform(0.12, 0.2)
    z_head = z_belt - nose_drop - bevel * 0.5 - light_h * 0.8
    z_tail = z_belt - tail_drop - bevel * 0.5 - light_h * 0.8
    heads, tails = [], []
    for sy in (1.0, -1.0):
        y = sy * (W / 2.0 - light_w * 0.7)
        heads.append(P.translate(P.box((0.04, light_w, light_h)), (x(1.0), y, z_head)))
        tails.append(P.translate(P.box((0.04, light_w, light_h)), (x(0.0), y, z_tail)))
    parts.append(Part("headlights", P.merge(heads), _light((1.0, 0.97, 0.85))))
    parts.append(Part("taillights", P.merge(tails), _light((0.8, 0.05, 0.05))))
    bumper_h = body_h * rng.uniform(0.15, 0.25)
    bumpers = [
        P.translate(P.rounded_box((0.12, W * 1.01, bumper_h), 0.03, 2), (xb, 0.0, z0 + bumper_h * 0.9))
        for xb in (x(0.0), x(1.0))
    ]
    parts.append(
        Part("bumpers", P.merge(bumpers), draw_material(rng, "rubber") if rng.uniform() < 0.5 else paint)
    )
    return parts


def _arch(x_axle: float, z_axle: float, radius: float, z_bottom: float) -> list:
    """Points of a wheel arch cut into the bottom edge, from its rear to its front end."""
    low = np.arcsin(np.clip((z_bottom - z_axle) / radius, -1.0, 1.0))
    points = P.arc_points((x_axle, z_axle), radius, np.pi - low, low, 14)
    return [tuple(p) for p in points]


def _side_extrusion(profile: list[tuple[float, float]], width: float):
    """Extrude an (x, z) side profile symmetrically across y."""
    return P.rotate(P.extrude(np.asarray(profile), width), np.pi / 2.0, "x")


def _light(color: tuple[float, float, float]) -> Material:
    return Material(color, roughness=0.2)
