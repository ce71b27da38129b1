"""Vessel: a boat or ship with a lofted hull, bow at +x. A sailboat (slim hull, deck, mast,
boom, mainsail and jib, keel fin, maybe a cabin top), a motor boat (planing hull, cabin or
console with a windscreen, outboard engine or none) or a ship (long deep hull, a stacked
superstructure with a bridge aft or midships, a funnel, optional containers or cranes).

Variation: type; length-to-beam and depth ratios; bow sharpness and sheer; sail sizes and
mast height; cabin size and windscreen rake; superstructure decks, funnel size and position,
cargo rows; hull colours with a boot stripe.
"""

from __future__ import annotations

import numpy as np
import trimesh

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (5.0, 60.0)  # length in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()

_GLASS = Material((0.07, 0.09, 0.12), roughness=0.05, metallic=0.2)
_SAIL = Material((0.96, 0.95, 0.92), roughness=0.8)
_WHITE = Material((0.94, 0.94, 0.93), roughness=0.4)


def _hull(
    length: float, beam: float, depth: float, bow: float, fullness: float, stations: int = 14, around: int = 9
) -> trimesh.Trimesh:
    """A closed lofted hull from the stern (x = -length/2) to the bow, the deck at z = depth and
    the keel at z = 0. ``bow`` (0..1) is how much of the length tapers into the bow; ``fullness``
    shapes the sections (about 1: a V, 4 and more: upright sides and a flat bottom)."""
    t = np.linspace(0.0, 1.0, stations)
    x = -length / 2 + length * t
    into_bow = np.clip((t - (1 - bow)) / bow, 0.0, 1.0)
    half = (
        beam
        / 2
        * np.sqrt(np.maximum(1.0 - into_bow**2, 0.0))
        * (0.88 + 0.12 * np.sin(np.pi * (0.5 + 0.5 * t)))
    )
    half = np.maximum(half, beam * 0.01)
    keel = depth * 0.25 * into_bow**2  # the keel line rises into the bow
    sheer = depth * (1.0 + 0.12 * into_bow**2)  # and the deck line a little
    a = np.linspace(0.0, 1.0, around)  # from the deck edge (0) down to the keel (1), on +y
    y_side = 1.0 - a**fullness  # full beam at the deck, narrowing to the keel
    z_side = 1.0 - a
    ring_y = np.concatenate([y_side, -y_side[::-1][1:]])  # +y side down, then back up -y
    ring_z = np.concatenate([z_side, z_side[::-1][1:]])
    rows = len(ring_y)
    vx = np.repeat(x, rows)
    vy = (half[:, None] * ring_y[None]).ravel()
    vz = (keel[:, None] + (sheer - keel)[:, None] * ring_z[None]).ravel()
    vertices = np.stack([vx, vy, vz], 1)
    idx = np.arange(stations * rows).reshape(stations, rows)
    a0, b0 = idx[:-1], idx[1:]
    a1, b1 = np.roll(a0, -1, 1), np.roll(b0, -1, 1)
    faces = [np.stack([a0, b0, b1], -1).reshape(-1, 3), np.stack([a0, b1, a1], -1).reshape(-1, 3)]
    for end in (0, stations - 1):  # transom and bow caps: fans from a centre vertex
        centre = len(vertices)
        vertices = np.vstack([vertices, vertices[idx[end]].mean(0)])
        ring = idx[end]
        fan = np.stack([np.full(rows, centre), ring, np.roll(ring, -1)], 1)
        faces.append(fan if end == 0 else fan[:, ::-1])
    faces = np.concatenate(faces)
    v = vertices
    volume = np.einsum("ij,ij->i", v[faces[:, 0]], np.cross(v[faces[:, 1]], v[faces[:, 2]])).sum()
    if volume < 0:
        faces = faces[:, ::-1]
    return trimesh.Trimesh(vertices, faces, process=False)


def build(rng: np.random.Generator) -> list[Part]:
    kind = str(rng.choice(["sailboat", "motorboat", "ship"], p=[0.35, 0.3, 0.35]))
    return {"sailboat": _sailboat, "motorboat": _motorboat, "ship": _ship}[kind](rng)


def _deck(hull: trimesh.Trimesh, depth: float) -> trimesh.Trimesh:
    """A thin deck plate: the hull's outline at deck height."""
    top = hull.vertices[hull.vertices[:, 2] > depth * 0.98]
    return P.convex_hull(
        np.vstack([top, top - [0, 0, depth * 0.03]]) * [0.99, 0.98, 1.0] + [0, 0, depth * 0.015]
    )


def _sailboat(rng) -> list[Part]:
    length = rng.uniform(8.0, 14.0)
    beam = length * rng.uniform(0.28, 0.35)
    depth = length * rng.uniform(0.08, 0.11)
    hull = _hull(length, beam, depth, rng.uniform(0.4, 0.6), rng.uniform(1.2, 2.0))
    paint = draw_material(rng, "car_paint", "solid") if rng.uniform() < 0.4 else _WHITE
    parts = [Part("hull", hull, paint), Part("deck", _deck(hull, depth), draw_material(rng, "wood"))]
    mast_x = length * rng.uniform(0.02, 0.15)
    mast_h = length * rng.uniform(1.1, 1.5)
    keel = P.translate(P.box((length * 0.2, 0.15, depth * 1.6)), (mast_x - length * 0.05, 0, -depth * 0.7))
    bulb = P.translate(
        P.scale(P.sphere(1.0, 12), (length * 0.12, 0.3, 0.25)), (mast_x - length * 0.06, 0, -depth * 1.5)
    )
    parts.append(Part("keel", P.merge([keel, bulb]), _DARK_KEEL))
    metal = Material((0.8, 0.8, 0.82), roughness=0.3, metallic=0.9)
    mast = P.translate(P.cylinder(length * 0.008, mast_h, 10), (mast_x, 0, depth + mast_h / 2))
    boom_l = length * rng.uniform(0.35, 0.5)
    boom_z = depth + mast_h * 0.08
    boom = P.translate(
        P.rotate(P.cylinder(length * 0.006, boom_l, 8), np.pi / 2, "y"), (mast_x - boom_l / 2, 0, boom_z)
    )
    parts.append(Part("mast", P.merge([mast, boom]), metal))
    thick = length * 0.004
    main = P.extrude(
        np.array(
            [
                (mast_x - 0.05, boom_z + 0.05),
                (mast_x - boom_l, boom_z + 0.05),
                (mast_x - 0.1, depth + mast_h * 0.97),
            ]
        ),
        thick,
    )
    sails = [P.rotate(main, np.pi / 2, "x")]
    if rng.uniform() < 0.85:  # a jib from the masthead region to the bow
        bow_x = length / 2 * 0.95
        jib_top = depth + mast_h * rng.uniform(0.7, 0.9)
        jib = P.extrude(
            np.array([(mast_x + 0.1, jib_top), (bow_x, depth * 1.1), (mast_x + 0.2, depth * 1.2)]), thick
        )
        sails.append(P.rotate(jib, np.pi / 2, "x"))
    angle = rng.uniform(-0.3, 0.3)  # sails sheeted to one side
    sails = [P.rotate(s, angle, "z", about=(mast_x, 0, 0)) for s in sails]
    parts.append(
        Part("sails", P.merge(sails), _SAIL if rng.uniform() < 0.8 else draw_material(rng, "fabric"))
    )
    if rng.uniform() < 0.6:
        cabin = P.translate(
            P.rounded_box((length * 0.3, beam * 0.55, depth * 0.4), depth * 0.1, 2),
            (mast_x - length * 0.12, 0, depth * 1.2),
        )
        parts.append(Part("cabin", cabin, _WHITE))
    return parts


_DARK_KEEL = Material((0.12, 0.12, 0.14), roughness=0.6)


def _motorboat(rng) -> list[Part]:
    length = rng.uniform(5.0, 12.0)
    beam = length * rng.uniform(0.3, 0.4)
    depth = length * rng.uniform(0.1, 0.14)
    hull = _hull(length, beam, depth, rng.uniform(0.35, 0.5), rng.uniform(1.0, 1.8))
    paint = draw_material(rng, "car_paint", "solid") if rng.uniform() < 0.5 else _WHITE
    parts = [
        Part("hull", hull, paint),
        Part("deck", _deck(hull, depth), _WHITE if paint is not _WHITE else draw_material(rng, "wood")),
    ]
    stripe = P.translate(P.box((length * 0.7, beam * 0.92, depth * 0.08)), (-length * 0.12, 0, depth * 0.75))
    parts.append(Part("stripe", stripe, draw_material(rng, "car_paint", "solid")))
    if rng.uniform() < 0.55:  # a cabin with windows
        cl = length * rng.uniform(0.3, 0.45)
        ch = depth * rng.uniform(0.6, 1.0)
        cx = -length * rng.uniform(0.0, 0.12)
        prof = np.array([(cx - cl / 2, 0), (cx + cl / 2, 0), (cx + cl / 2 - ch * 0.8, ch), (cx - cl / 2, ch)])
        cabin = P.translate(P.rotate(P.extrude(prof, beam * 0.7), np.pi / 2, "x"), (0, 0, depth))
        win = P.translate(P.box((cl * 0.6, beam * 0.72, ch * 0.35)), (cx - cl * 0.05, 0, depth + ch * 0.55))
        parts += [Part("cabin", cabin, _WHITE), Part("windows", win, _GLASS)]
    else:  # centre console with a raked windscreen
        cx = -length * 0.05
        console = P.translate(P.box((length * 0.12, beam * 0.35, depth * 0.7)), (cx, 0, depth * 1.35))
        screen = P.translate(
            P.rotate(P.box((0.02, beam * 0.4, depth * 0.4)), -0.5, "y"), (cx + length * 0.07, 0, depth * 1.85)
        )
        parts += [
            Part("console", console, _WHITE),
            Part("windscreen", screen, Material((0.4, 0.5, 0.55), roughness=0.05)),
        ]
        if rng.uniform() < 0.5:
            rails = [
                P.rod(
                    (cx - length * 0.1, s * beam * 0.3, depth * 1.7 + depth * 0.6),
                    (cx + length * 0.05, s * beam * 0.3, depth * 2.3),
                    0.03,
                    6,
                )
                for s in (1, -1)
            ]
            t_top = P.translate(P.box((length * 0.2, beam * 0.7, 0.05)), (cx - length * 0.03, 0, depth * 2.3))
            parts.append(Part("t_top", P.merge(rails + [t_top]), _WHITE))
    if rng.uniform() < 0.6:  # outboard engines on the transom
        count = int(rng.integers(1, 3))
        engines = [
            P.translate(
                P.rounded_box((depth * 0.5, beam * 0.12, depth * 1.2), depth * 0.1, 2),
                (-length / 2 - depth * 0.2, y, depth * 0.8),
            )
            for y in np.linspace(-beam * 0.15, beam * 0.15, count)
        ]
        parts.append(
            Part(
                "engines",
                P.merge(engines),
                Material((0.1, 0.1, 0.1), roughness=0.4) if rng.uniform() < 0.6 else _WHITE,
            )
        )
    return parts


def _ship(rng) -> list[Part]:
    length = rng.uniform(40.0, 60.0)
    beam = length * rng.uniform(0.13, 0.18)
    depth = length * rng.uniform(0.07, 0.1)
    hull = _hull(length, beam, depth, rng.uniform(0.2, 0.35), rng.uniform(4.0, 8.0), stations=16)
    hull_m = Material(
        ((0.1, 0.1, 0.12), (0.12, 0.2, 0.4), (0.6, 0.1, 0.08), (0.2, 0.35, 0.2), (0.9, 0.9, 0.9))[
            rng.integers(5)
        ],
        roughness=0.5,
    )
    parts = [
        Part("hull", hull, hull_m),
        Part(
            "deck",
            _deck(hull, depth),
            Material(
                ((0.45, 0.5, 0.45), (0.5, 0.2, 0.12), (0.55, 0.55, 0.55))[rng.integers(3)], roughness=0.8
            ),
        ),
    ]
    boot = P.translate(P.box((length * 0.8, beam * 0.9, depth * 0.25)), (-length * 0.05, 0, depth * 0.2))
    parts.append(Part("boot_stripe", boot, Material((0.6, 0.1, 0.08), roughness=0.6)))
    aft = rng.uniform() < 0.7
    sx = -length * 0.35 if aft else length * rng.uniform(-0.05, 0.1)
    decks = int(rng.integers(2, 5))
    dl, dw, dh = length * rng.uniform(0.1, 0.18), beam * rng.uniform(0.7, 0.9), depth * rng.uniform(0.3, 0.45)
    blocks, windows = [], []
    for k in range(decks):
        f = 1.0 - 0.12 * k
        z = depth + dh * (k + 0.5)
        blocks.append(P.translate(P.box((dl * f, dw * (f if k < decks - 1 else 1.15), dh)), (sx, 0, z)))
        windows.append(P.translate(P.box((dl * f + 0.05, dw * 0.8 * f, dh * 0.3)), (sx, 0, z + dh * 0.1)))
    parts += [Part("superstructure", P.merge(blocks), _WHITE), Part("windows", P.merge(windows), _GLASS)]
    funnel_h = depth * rng.uniform(0.8, 1.4)
    fx = sx - dl * 0.5 - depth * 0.3 if aft else sx - dl * 0.3
    funnel = P.translate(
        P.scale(P.frustum(1.0, 0.85, funnel_h, 16), (depth * 0.45, depth * 0.3, 1.0)),
        (fx, 0, depth + dh * decks * 0.6 + funnel_h / 2),
    )
    parts.append(Part("funnel", funnel, draw_material(rng, "car_paint", "solid")))
    mast = P.translate(P.cylinder(depth * 0.04, depth * 1.2, 8), (sx, 0, depth + dh * decks + depth * 0.6))
    parts.append(Part("mast", mast, _WHITE))
    if aft and rng.uniform() < 0.6:  # container rows on the foredeck
        rows = int(rng.integers(3, 7))
        tiers = int(rng.integers(1, 4))
        start, stop = sx + dl * 0.6, length * 0.32
        xs = np.linspace(start, stop, rows)
        cont = [
            P.translate(
                P.box((length * 0.06, beam * 0.8, depth * 0.28 * tiers)), (x, 0, depth + depth * 0.14 * tiers)
            )
            for x in xs
        ]
        parts.append(Part("containers", P.merge(cont), draw_material(rng, "car_paint", "solid")))
    elif rng.uniform() < 0.6:  # cranes
        cranes = []
        for x in np.linspace(length * 0.05, length * 0.3, int(rng.integers(1, 3))):
            cranes.append(P.rod((x, 0, depth), (x, 0, depth * 2.2), depth * 0.06, 8))
            cranes.append(P.rod((x, 0, depth * 2.0), (x + length * 0.1, 0, depth * 1.5), depth * 0.04, 6))
        parts.append(Part("cranes", P.merge(cranes), Material((0.9, 0.7, 0.1), roughness=0.5)))
    return parts
