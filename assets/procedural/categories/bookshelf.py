"""Bookshelf: two side panels, a top and a bottom, shelves between them (front at +x), books.

Variation: height and width (tall narrow bookcase to low wide unit), depth, board thickness,
2-7 shelves, back panel or open back, vertical dividers (cubby grid) or none, a plinth or feet,
a pair of doors over the lowest compartment, books on none / some / all shelves with varying
heights, thicknesses, counts, leaning books and colours.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.8, 2.2)  # largest extent in metres (height of a bookcase, width of a low unit)
SIZE_AXIS = "max"
SYMMETRY = Symmetry.none()

_BOOK_COLOURS = (
    (0.55, 0.1, 0.1),
    (0.1, 0.2, 0.45),
    (0.12, 0.35, 0.18),
    (0.85, 0.8, 0.7),
    (0.15, 0.15, 0.15),
    (0.8, 0.55, 0.1),
    (0.45, 0.25, 0.5),
    (0.9, 0.9, 0.9),
)


def build(rng: np.random.Generator) -> list[Part]:
    shape = str(rng.choice(["tall", "square", "low"], p=[0.5, 0.25, 0.25]))
    H = {"tall": (1.6, 2.1), "square": (0.9, 1.4), "low": (0.6, 0.9)}[shape]
    H = rng.uniform(*H)
    Wd = {"tall": (0.6, 1.0), "square": (0.8, 1.4), "low": (1.2, 1.9)}[shape]
    Wd = rng.uniform(*Wd)
    D = rng.uniform(0.25, 0.4)
    t = rng.uniform(0.016, 0.035)
    plinth = rng.uniform(0.04, 0.1) if rng.uniform() < 0.5 else 0.0
    count = max(int(round((H - plinth) / rng.uniform(0.28, 0.4))), 2)  # compartments
    z_edges = np.linspace(plinth + t, H - t, count + 1)

    centres, extents = [], []
    for s in (1, -1):  # sides
        centres.append((0, s * (Wd / 2 - t / 2), H / 2))
        extents.append((D, t, H))
    for z in z_edges:  # top, bottom and shelves (the boards sit on the edges' lower side)
        centres.append((0, 0, z - t / 2 if z < H - t else H - t / 2))
        extents.append((D, Wd - 2 * t, t))
    dividers = int(rng.choice([0, 1, 2, 3], p=[0.55, 0.2, 0.15, 0.1])) if Wd > 0.7 else 0
    y_edges = np.linspace(-Wd / 2 + t, Wd / 2 - t, dividers + 2)
    for y in y_edges[1:-1]:
        centres.append((0, y, (plinth + H) / 2))
        extents.append((D, t, H - plinth - 2 * t))
    if plinth > 0:
        centres.append((D / 2 - 0.02, 0, plinth / 2))
        extents.append((0.02, Wd - 2 * t, plinth))
    if rng.uniform() < 0.6:  # back panel
        centres.append((-D / 2 + 0.004, 0, (plinth + H) / 2))
        extents.append((0.008, Wd - 0.01, H - plinth - 0.01))
    wood = draw_material(rng, str(rng.choice(["wood", "plastic", "metal"], p=[0.7, 0.2, 0.1])))
    parts = [Part("carcass", P.boxes(centres, extents), wood)]

    first = 0
    if rng.uniform() < 0.25:  # doors over the lowest row of compartments
        first = 1
        z0, z1 = z_edges[0], z_edges[1] - t
        doors, knobs = [], []
        for a, b in zip(y_edges[:-1], y_edges[1:], strict=True):
            leaves = 2 if b - a > 0.5 else 1
            edges = np.linspace(a, b, leaves + 1)
            for k, (c, d) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
                doors.append(
                    ((D / 2 + 0.01, (c + d) / 2, (z0 + z1) / 2), (0.018, d - c - 0.004, z1 - z0 - 0.004))
                )
                ky = d - 0.04 if k == 0 and leaves == 2 else (c + 0.04 if leaves == 2 else d - 0.04)
                knobs.append(((D / 2 + 0.03, ky, z1 - 0.08), (0.02, 0.02, 0.02)))
        c, e = zip(*doors, strict=True)
        parts.append(
            Part("doors", P.boxes(c, e), wood if rng.uniform() < 0.5 else draw_material(rng, "wood"))
        )
        c, e = zip(*knobs, strict=True)
        parts.append(Part("knobs", P.boxes(c, e), draw_material(rng, "metal")))

    # Books, in three colour groups so a shelf reads as many books.
    fill = rng.uniform(0.3, 1.0) if rng.uniform() < 0.85 else 0.0
    groups = [[], [], []]
    for i in range(first, count):
        z0, z1 = z_edges[i], z_edges[i + 1] - t
        for a, b in zip(y_edges[:-1], y_edges[1:], strict=True):
            if rng.uniform() > fill:
                continue
            span = (b - a - t) * rng.uniform(0.4, 1.0)
            widths = rng.uniform(0.02, 0.05, int(span / 0.02) + 1)
            widths = widths[np.cumsum(widths) <= span]
            if len(widths) == 0:
                continue
            heights = np.minimum((z1 - z0) * rng.uniform(0.6, 0.92, len(widths)), z1 - z0 - 0.01)
            depths = D * rng.uniform(0.6, 0.85, len(widths))
            y = (
                a
                + (t if a > -Wd / 2 + t else 0)
                + (rng.uniform() * (b - a - t - span))
                + np.cumsum(widths)
                - widths / 2
            )
            which = rng.integers(0, 3, len(widths))
            for k in range(3):
                sel = which == k
                if sel.any():
                    groups[k].append(
                        (
                            np.stack([D / 2 - depths[sel] / 2 - 0.01, y[sel], z0 + heights[sel] / 2], 1),
                            np.stack([depths[sel], widths[sel] * 0.95, heights[sel]], 1),
                        )
                    )
    for k, group in enumerate(groups):
        if group:
            c = np.concatenate([g[0] for g in group])
            e = np.concatenate([g[1] for g in group])
            colour = _BOOK_COLOURS[rng.integers(len(_BOOK_COLOURS))]
            parts.append(Part(f"books_{k}", P.boxes(c, e), Material(colour, roughness=0.7)))
    return parts
