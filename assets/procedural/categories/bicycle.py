"""Bicycle: two spoked wheels in the xz plane (front at +x), a tube frame, fork, saddle, handlebar.

Variation: frame style (diamond with a level top tube, sloping mountain-bike top tube, curved
step-through frame, small-wheeled BMX), wheel size and tyre width, spoke count or solid disc
wheels, wheelbase and frame angles, tube thickness, handlebar (flat, riser, drop, swept-back
cruiser), saddle height, and extras: rear rack, front basket, mudguards, kickstand.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (1.5, 1.9)  # length in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()


def _xz(p, y: float = 0.0) -> np.ndarray:
    return np.array([p[0], y, p[1]], dtype=np.float64)


def _axle(centre, radius: float, width: float, segments: int = 12):
    """A cylinder along y centred on ``centre`` (hubs, chainrings, grips)."""
    c = np.asarray(centre, np.float64)
    return P.rod(c - (0, width / 2, 0), c + (0, width / 2, 0), radius, segments)


def _ring(centre, major: float, minor: float, nu: int = 32, nv: int = 8):
    """A closed torus in the xz plane (axis along y) around ``centre`` (tyres, rims)."""
    return P.translate(
        P.rotate(P.torus(major, minor, major_segments=nu, minor_segments=nv), np.pi / 2, "x"), centre
    )


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["diamond", "mountain", "step", "bmx"], p=[0.35, 0.3, 0.2, 0.15]))
    r = {"diamond": (0.33, 0.35), "mountain": (0.33, 0.37), "step": (0.31, 0.35), "bmx": (0.24, 0.27)}[style]
    r = rng.uniform(*r)
    tyre = {
        "diamond": (0.012, 0.018),
        "mountain": (0.025, 0.032),
        "step": (0.017, 0.024),
        "bmx": (0.025, 0.03),
    }
    tube_t = rng.uniform(*tyre[style])
    wb = rng.uniform(0.95, 1.12) if style != "bmx" else rng.uniform(0.85, 0.95)
    R, F = np.array([-wb / 2.0, r]), np.array([wb / 2.0, r])
    tr = rng.uniform(0.014, 0.02) if style != "mountain" else rng.uniform(0.02, 0.028)

    bb = np.array([R[0] + rng.uniform(0.4, 0.46), r - rng.uniform(0.03, 0.08)])
    sa = np.radians(rng.uniform(70, 75))
    seat_dir = np.array([-np.cos(sa), np.sin(sa)])
    st_len = (r + 0.1) * rng.uniform(1.35, 1.7) if style != "bmx" else 0.3
    st_top = bb + seat_dir * st_len
    ha = np.radians(rng.uniform(68, 74))
    steer = np.array([-np.cos(ha), np.sin(ha)])
    hb = F + steer * (r + rng.uniform(0.04, 0.1))
    ht = hb + steer * rng.uniform(0.1, 0.2)

    frame, rods = [], []  # rods: (start, end, radius), merged into one mesh below

    def tube(a, b, rad=tr, y=0.0, y_end=None):
        rods.append((_xz(a, y), _xz(b, y if y_end is None else y_end), rad))

    tube(hb, ht, tr * 1.25)
    if style == "step":  # a curved down tube, low, plus a parallel lower tube
        mid = bb + np.array([0.25 * wb, 0.06])
        path = [_xz(p) for p in _bezier(bb, mid, hb, 10)]
        frame.append(P.sweep(np.asarray(path), tr * 1.2, 10))
        tube(bb + seat_dir * st_len * 0.3, (bb + hb) / 2 + np.array([0.0, 0.12]), tr)
    else:
        tube(bb, hb, tr * 1.15)
        top_at = st_top - seat_dir * (0.05 if style == "diamond" else st_len * rng.uniform(0.25, 0.4))
        tube(top_at, ht - steer * 0.03, tr)
    tube(bb, st_top, tr)
    for y in (0.06, -0.06):
        tube(bb, R, tr * 0.65, y * 0.5, y)  # chain stays
        tube(st_top - seat_dir * 0.03, R, tr * 0.6, y * 0.3, y)  # seat stays
        tube(hb, F, tr * 0.75, y * 0.4, y)  # fork blades
    starts, ends, radii = zip(*rods, strict=True)
    frame.append(P.rods(starts, ends, radii, 10))

    # Wheels.
    disc = style == "bmx" and rng.uniform() < 0.4 or rng.uniform() < 0.08
    spokes = int(rng.choice([6, 8, 12, 16]))
    tyres, rims = [], []
    for c in (R, F):
        tyres.append(_ring(_xz(c), r - tube_t, tube_t))
        rim = [_axle((0, 0, 0), r * 0.08, 0.1)]
        if disc:
            rim.append(_axle((0, 0, 0), r - tube_t * 1.5, 0.02, 24))
        else:
            rim.append(_ring((0, 0, 0), r - 2.2 * tube_t, 0.008, 32, 6))
            a = np.linspace(0.0, 2.0 * np.pi, spokes, endpoint=False)
            tips = (r - 2.2 * tube_t) * np.stack([np.cos(a), np.zeros_like(a), np.sin(a)], 1)
            rim.append(P.rods(np.zeros_like(tips), tips, 0.003, 4))
        rims.append(P.translate(P.merge(rim), _xz(c)))

    # Seat post, saddle, stem, handlebar.
    saddle_h = rng.uniform(0.08, 0.22) if style != "bmx" else 0.05
    post_top = st_top + seat_dir * saddle_h
    metal = draw_material(rng, "metal")
    bits = [P.rod(_xz(st_top), _xz(post_top), tr * 0.7, 8)]
    saddle = P.scale(P.sphere(1.0, 12), (0.13, 0.06 if style != "step" else 0.1, 0.025))
    saddle = P.merge([saddle, P.translate(P.scale(P.sphere(1.0, 10), (0.06, 0.045, 0.02)), (0.1, 0, 0))])
    saddle = P.translate(saddle, _xz(post_top + np.array([-0.03, 0.03])))
    stem_top = ht + steer * rng.uniform(0.03, 0.12)
    bar_style = str(rng.choice(["flat", "riser", "drop", "cruiser"]))
    if style == "diamond" and rng.uniform() < 0.6:
        bar_style = "drop"
    if style == "mountain":
        bar_style = str(rng.choice(["flat", "riser"]))
    reach = rng.uniform(0.05, 0.12)
    clamp = stem_top + np.array([reach, 0.02])
    bits.append(P.rod(_xz(ht), _xz(stem_top), tr * 0.8, 8))
    bits.append(P.rod(_xz(stem_top), _xz(clamp), tr * 0.7, 8))
    half = {"flat": 0.32, "riser": 0.36, "drop": 0.21, "cruiser": 0.3}[bar_style] * rng.uniform(0.9, 1.1)
    cx, cz = clamp
    if bar_style in ("flat", "riser"):
        rise = 0.0 if bar_style == "flat" else 0.06
        path = [
            (cx, -half, cz + rise),
            (cx, -0.08, cz + rise),
            (cx, -0.04, cz),
            (cx, 0.04, cz),
            (cx, 0.08, cz + rise),
            (cx, half, cz + rise),
        ]
        grips = [(cx, s * (half - 0.06), cz + rise) for s in (1, -1)]
    elif bar_style == "drop":
        path = []
        for s in (-1, 1):
            a = np.linspace(0.5 * np.pi, -0.7 * np.pi, 10)
            hook = [(cx + 0.06 + 0.07 * np.cos(t) * 0.7, s * half, cz - 0.07 + 0.07 * np.sin(t)) for t in a]
            seg = [(cx, s * 0.02, cz), (cx + 0.02, s * half * 0.8, cz), *hook]
            path.append(seg[::-1] if s < 0 else seg)
        path = path[0] + path[1]
        grips = []
    else:
        path = [
            (cx - 0.18, -half, cz + 0.08),
            (cx - 0.05, -half * 0.8, cz + 0.06),
            (cx, -0.1, cz),
            (cx, 0.1, cz),
            (cx - 0.05, half * 0.8, cz + 0.06),
            (cx - 0.18, half, cz + 0.08),
        ]
        grips = [path[0], path[-1]]
    bar = P.sweep(np.asarray(path, dtype=np.float64), 0.011, 8)
    grip_mesh = [_axle(g, 0.016, 0.11, 10) for g in grips]

    # Drive: chainring, cranks and pedals on the +y side; a sprocket at the rear axle.
    ring_r = rng.uniform(0.08, 0.11)
    drive = [
        _axle(_xz(bb, 0.045), ring_r, 0.006, 24),
        _axle(_xz(R, 0.045), 0.04, 0.006, 16),
    ]
    crank_a = rng.uniform(0, np.pi)
    arm = 0.17
    for s, a in ((1, crank_a), (-1, crank_a + np.pi)):
        tip = bb + arm * np.array([np.cos(a), np.sin(a)])
        drive.append(P.rod(_xz(bb, s * 0.06), _xz(tip, s * 0.06), 0.01, 8))
        drive.append(P.translate(P.box((0.09, 0.09, 0.02)), _xz(tip, s * 0.1)))
    drive.append(P.rod(_xz(bb, -0.07), _xz(bb, 0.07), 0.022, 12))  # bottom bracket shell

    paint = draw_material(rng, str(rng.choice(["car_paint", "plastic", "metal"], p=[0.5, 0.35, 0.15])))
    rubber = draw_material(rng, "rubber")
    parts = [
        Part("frame", P.merge(frame), paint),
        Part("tyres", P.merge(tyres), rubber),
        Part("wheels", P.merge(rims), metal),
        Part("seatpost_stem", P.merge(bits), metal),
        Part("saddle", saddle, draw_material(rng, str(rng.choice(["rubber", "fabric", "plastic"])))),
        Part("handlebar", bar, metal if rng.uniform() < 0.7 else paint),
        Part("drive", P.merge(drive), draw_material(rng, "metal")),
    ]
    if grip_mesh:
        parts.append(Part("grips", P.merge(grip_mesh), draw_material(rng, "rubber")))

    # Extras.
    if rng.uniform() < 0.3 and style != "bmx":  # mudguards
        guards = []
        for c, start in ((R, 0.1 * np.pi), (F, 0.25 * np.pi)):
            g = P.torus(r + 0.02, 0.012, arc=0.65 * np.pi, major_segments=20, minor_segments=6)
            g = P.scale(g, (1.0, 1.0, 3.0))
            g = P.rotate(P.rotate(g, start, "z"), np.pi / 2, "x")
            guards.append(P.translate(g, _xz(c)))
        parts.append(Part("mudguards", P.merge(guards), paint if rng.uniform() < 0.5 else metal))
    if rng.uniform() < 0.3 and style != "bmx":  # rear rack
        top = R + np.array([0.02, r + 0.08])
        rack = [P.translate(P.box((0.4, 0.14, 0.012)), _xz(top + np.array([-0.02, 0.0])))]
        for y in (0.07, -0.07):
            rack.append(P.rod(_xz(R, y), _xz(top + np.array([-0.15, 0.0]), y), 0.006, 6))
            rack.append(
                P.rod(_xz(st_top - seat_dir * 0.05, y * 0.5), _xz(top + np.array([0.15, 0.0]), y), 0.006, 6)
            )
        parts.append(Part("rack", P.merge(rack), metal))
    if rng.uniform() < 0.25 and style in ("step", "diamond"):  # front basket
        bw, bd, bh = rng.uniform(0.28, 0.38), rng.uniform(0.22, 0.3), rng.uniform(0.18, 0.25)
        centre = np.array([F[0] + 0.05, 0.0, clamp[1] - 0.05 - bh / 2])
        basket = _open_box(bd, bw, bh)
        parts.append(
            Part(
                "basket", P.translate(basket, centre), draw_material(rng, str(rng.choice(["wood", "metal"])))
            )
        )
    if rng.uniform() < 0.35:
        foot = bb + np.array([-0.25, -bb[1] + 0.005])
        parts.append(Part("kickstand", P.rod(_xz(bb, -0.05), _xz(foot, -0.12), 0.008, 8), metal))
    return parts


def _bezier(a, b, c, count: int) -> list[np.ndarray]:
    t = np.linspace(0.0, 1.0, count)[:, None]
    return list((1 - t) ** 2 * a + 2 * (1 - t) * t * b + t**2 * c)


def _open_box(depth: float, width: float, height: float):
    w = 0.01
    walls = [
        P.translate(P.box((depth, width, w)), (0, 0, -height / 2)),
        P.translate(P.box((w, width, height)), (depth / 2, 0, 0)),
        P.translate(P.box((w, width, height)), (-depth / 2, 0, 0)),
        P.translate(P.box((depth, w, height)), (0, width / 2, 0)),
        P.translate(P.box((depth, w, height)), (0, -width / 2, 0)),
    ]
    return P.merge(walls)
