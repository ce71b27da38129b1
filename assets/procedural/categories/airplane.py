"""Airplane: a lathed fuselage along x (nose at +x), two wings, a tail and engines or propellers.

Variation: style (swept-wing jet airliner with 2 or 4 podded engines under the wings, regional
jet with 2 engines on the rear fuselage and a T-tail, high-wing turboprop with 2 or 4 propellers,
low-wing light aircraft with one nose propeller, delta-winged fighter with a fin and no
engines outside); fuselage slenderness, wing span, chord, sweep, taper, dihedral and position
(low / mid / high), conventional or T-tail, fin height and sweep, engine size.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (20.0, 70.0)  # fuselage length in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()

_LENGTH = 40.0


def build(rng: np.random.Generator) -> list[Part]:
    L = _LENGTH
    style = str(
        rng.choice(["airliner", "regional", "turboprop", "light", "fighter"], p=[0.35, 0.15, 0.2, 0.15, 0.15])
    )
    slender = {
        "airliner": (0.09, 0.12),
        "regional": (0.08, 0.1),
        "turboprop": (0.08, 0.11),
        "light": (0.1, 0.13),
        "fighter": (0.07, 0.1),
    }[style]
    R = L * rng.uniform(*slender) / 2.0
    fuselage = _fuselage(rng, L, R, style)

    # Wings: a trapezoid planform per side, leading-edge sweep, dihedral, a vertical position.
    sweep_deg = {
        "airliner": (25, 38),
        "regional": (15, 30),
        "turboprop": (0, 6),
        "light": (0, 5),
        "fighter": (40, 60),
    }[style]
    sweep = np.radians(rng.uniform(*sweep_deg))
    span = (
        L
        * {
            "airliner": (0.85, 1.05),
            "regional": (0.75, 0.95),
            "turboprop": (0.9, 1.15),
            "light": (1.1, 1.4),
            "fighter": (0.55, 0.7),
        }[style][0]
        * rng.uniform(1.0, 1.2)
    )
    semi = span / 2.0
    root = L * (rng.uniform(0.38, 0.5) if style == "fighter" else rng.uniform(0.12, 0.2))
    taper = rng.uniform(0.05, 0.15) if style == "fighter" else rng.uniform(0.25, 0.6)
    wing_z = {"low": -0.6 * R, "mid": 0.0, "high": 0.75 * R}[
        "high"
        if style == "turboprop"
        else (
            "high" if style == "light" and rng.uniform() < 0.5 else ("mid" if style == "fighter" else "low")
        )
    ]
    x_le = L * (rng.uniform(0.12, 0.22) if style == "fighter" else rng.uniform(0.02, 0.15))
    dihedral = np.radians(rng.uniform(-1.0, 2.0) if wing_z > 0 else rng.uniform(2.0, 7.0))
    thick = max(root * 0.12, 0.15)
    wings = _wing_pair(x_le, root, taper, semi, sweep, dihedral, thick, (0.0, wing_z * 0.85))

    # Tail: fin on top at the rear; stabilisers on the fuselage or on top of the fin (T-tail).
    t_tail = style == "regional" or (style in ("turboprop", "light") and rng.uniform() < 0.4)
    fin_h = L * rng.uniform(0.12, 0.2)
    fin_root = L * rng.uniform(0.12, 0.18)
    fin_sweep = np.radians(rng.uniform(25, 50))
    x_tail = -L / 2.0
    fin_outline = [
        (x_tail + 0.02 * L, 0.0),
        (x_tail + 0.02 * L + fin_root, 0.0),
        (x_tail + 0.02 * L + fin_root * 0.35 + fin_h * np.tan(fin_sweep) * 0.3, fin_h),
        (x_tail + 0.02 * L + fin_h * np.tan(fin_sweep) * 0.3, fin_h),
    ]
    fin_outline = [(x - fin_h * np.tan(fin_sweep) * 0.3, z) for x, z in fin_outline]
    fin = P.rotate(P.extrude(np.asarray(fin_outline), thick * 0.8), np.pi / 2.0, "x")
    fin = P.translate(fin, (0, 0, R * 0.5))
    tail = [fin]
    if style != "fighter" or rng.uniform() < 0.35:
        stab_semi = semi * rng.uniform(0.28, 0.38)
        stab_root = fin_root * rng.uniform(0.7, 1.0)
        stab_z = R * 0.5 + fin_h * 0.95 if t_tail else R * 0.2
        stab_x = x_tail + 0.02 * L + stab_root - (fin_h * np.tan(fin_sweep) * 0.7 if t_tail else 0.0)
        tail.append(
            _wing_pair(
                stab_x,
                stab_root,
                0.5,
                stab_semi,
                sweep * 0.9 + 0.1,
                np.radians(3),
                thick * 0.6,
                (0.0, stab_z),
            )
        )
    if style == "fighter" and rng.uniform() < 0.4:  # twin fins
        tail = [P.rotate(P.translate(fin, (0, 0, -R * 0.5)), s * 0.3, "x") for s in (1, -1)]
        tail = [P.translate(t, (0, s * R * 0.7, R * 0.4)) for t, s in zip(tail, (1, -1), strict=True)]

    paint = draw_material(rng, str(rng.choice(["plastic", "metal", "car_paint"], p=[0.45, 0.3, 0.25])))
    if style == "fighter":
        grey = float(rng.uniform(0.35, 0.6))
        paint = Material((grey, grey, grey * 1.05), roughness=0.6)
    trim = draw_material(rng, str(rng.choice(["car_paint", "plastic"])))
    parts = [
        Part("fuselage", fuselage, paint),
        Part("wings", wings, paint if rng.uniform() < 0.6 else trim),
        Part("tail", P.merge(tail), trim if rng.uniform() < 0.6 else paint),
    ]

    # Engines and propellers.
    engines, props = [], []
    if style == "airliner":
        count = int(rng.choice([2, 4], p=[0.7, 0.3]))
        er = R * rng.uniform(0.35, 0.55)
        fracs = [rng.uniform(0.3, 0.4)] if count == 2 else [rng.uniform(0.25, 0.32), rng.uniform(0.55, 0.65)]
        for f in fracs:
            y = f * semi
            x_at = x_le - y * np.tan(sweep) + er * 1.2
            z_at = wing_z * 0.85 + y * np.tan(dihedral) - er * 1.3
            for s in (1, -1):
                engines.append(_nacelle(er, er * 5.0, (x_at, s * y, z_at)))
    elif style == "regional":
        er = R * rng.uniform(0.3, 0.42)
        for s in (1, -1):
            engines.append(_nacelle(er, er * 5.0, (x_tail + 0.25 * L, s * (R + er * 1.1), R * 0.35)))
            engines.append(
                P.translate(
                    P.box((er * 2.5, er * 1.5, er * 0.4)), (x_tail + 0.25 * L, s * (R + 0.3 * er), R * 0.35)
                )
            )
    elif style == "turboprop":
        count = int(rng.choice([2, 4], p=[0.7, 0.3]))
        er = R * rng.uniform(0.25, 0.35)
        prop_r = er * rng.uniform(2.5, 3.5)
        fracs = [0.3] if count == 2 else [0.25, 0.5]
        blades = int(rng.integers(3, 7))
        for f in fracs:
            y = f * semi * rng.uniform(0.9, 1.1)
            x_at = x_le - y * np.tan(sweep) + er * 2.5
            z_at = wing_z * 0.85 - er * 0.4
            for s in (1, -1):
                engines.append(_nacelle(er, er * 7.0, (x_at - er * 2.0, s * y, z_at), closed_back=True))
                props.append(_propeller(prop_r, blades, (x_at + er * 1.6, s * y, z_at), rng))
    elif style == "light":
        props.append(
            _propeller(R * rng.uniform(1.8, 2.4), int(rng.integers(2, 4)), (L / 2.0 + 0.2, 0, 0), rng)
        )
    parts_engines = [Part("engines", P.merge(engines), draw_material(rng, "metal"))] if engines else []
    parts += parts_engines
    if props:
        parts.append(Part("propellers", P.merge(props), draw_material(rng, "plastic")))
    # Cockpit glazing near the nose.
    cockpit = P.translate(
        P.scale(P.sphere(1.0, 16), (R * 1.2, R * 0.75, R * 0.45)),
        (L / 2.0 - R * (3.2 if style == "fighter" else 1.9), 0, R * (0.65 if style == "fighter" else 0.5)),
    )
    parts.append(Part("cockpit", cockpit, draw_material(rng, "glass")))
    return parts


def _fuselage(rng, L: float, R: float, style: str):
    """Lathe a nose-to-tail profile around z, then lay it along x (nose at +x)."""
    nose = R * (rng.uniform(2.5, 4.0) if style == "fighter" else rng.uniform(1.2, 2.2))
    tail = L * rng.uniform(0.22, 0.32)
    t = np.linspace(0.0, 1.0, 7)[1:]
    z_nose = np.linspace(L / 2.0, L / 2.0 - nose, 7)[1:]
    r_nose = R * np.sqrt(t) if style != "fighter" else R * t**0.8
    z_tail = np.linspace(-L / 2.0 + tail, -L / 2.0, 7)
    tail_end = R * rng.uniform(0.12, 0.3)
    r_tail = R - (R - tail_end) * np.linspace(0.0, 1.0, 7) ** 1.5
    profile = np.concatenate(
        [[[0.0, L / 2.0]], np.stack([r_nose, z_nose], 1), np.stack([r_tail, z_tail], 1), [[0.0, -L / 2.0]]]
    )
    body = P.lathe(profile, segments=24)
    body = P.rotate(body, np.pi / 2.0, "y")  # +z -> +x
    # The tail cone rises so the bottom sweeps up to the fin.
    v = body.vertices.copy()
    rear = np.clip((-L / 2.0 + tail - v[:, 0]) / tail, 0.0, 1.0)
    v[:, 2] += rear * (R - tail_end) * 0.8
    return P._mesh(v, body.faces)


def _wing_pair(x_le, root, taper, semi, sweep, dihedral, thick, yz):
    """Two mirrored trapezoidal wings whose roots meet at y = 0 at height ``yz[1]``."""
    tip = root * taper
    x_tip = x_le - semi * np.tan(sweep)
    outline = np.array([(x_le, 0.0), (x_le - root, 0.0), (x_tip - tip, semi), (x_tip, semi)])
    half = P.extrude(outline, thick)
    half = P.rotate(half, dihedral, "x")
    pair = P.merge([half, P.mirror(half, "y")])
    return P.translate(pair, (0.0, yz[0], yz[1]))


def _nacelle(r: float, length: float, centre, closed_back: bool = False):
    profile = [
        (0.0, -length / 2),
        (r * 0.6, -length / 2),
        (r, -length / 4),
        (r * 1.05, length * 0.3),
        (r * 0.95, length / 2),
        (0.0, length / 2),
    ]
    if not closed_back:
        profile[1] = (r * 0.7, -length / 2)
    body = P.rotate(P.lathe(profile, segments=16), np.pi / 2.0, "y")
    return P.translate(body, centre)


def _propeller(radius: float, blades: int, centre, rng):
    hub = P.rotate(P.frustum(radius * 0.15, radius * 0.02, radius * 0.35, 12), np.pi / 2.0, "y")
    pieces = [hub]
    phase = rng.uniform(0, np.pi)
    for k in range(blades):
        a = phase + 2.0 * np.pi * k / blades
        blade = P.box((radius * 0.05, radius * 0.14, radius))
        blade = P.rotate(P.translate(blade, (0, 0, radius / 2.0)), a, "x")
        pieces.append(blade)
    return P.translate(P.merge(pieces), centre)
