"""Cabinet: a closed carcass (front at +x) whose front is doors and / or drawers with handles.

Variation: style (tall wardrobe with 1-3 doors, chest of drawers with 2-6 rows, low sideboard
mixing doors and drawers in 2-4 columns, metal filing cabinet with 2-5 deep drawers, small
nightstand with a drawer over a door or an open shelf); proportions, top overhang, plinth / legs
/ feet / none, handle style (knobs, bars, long vertical pulls, recessed lips), materials.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (0.5, 2.2)  # largest extent in metres
SIZE_AXIS = "max"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    style = str(
        rng.choice(
            ["wardrobe", "chest", "sideboard", "filing", "nightstand"], p=[0.22, 0.25, 0.23, 0.15, 0.15]
        )
    )
    H, W, D = {
        "wardrobe": ((1.7, 2.1), (0.8, 1.6), (0.5, 0.62)),
        "chest": ((0.7, 1.3), (0.6, 1.2), (0.4, 0.55)),
        "sideboard": ((0.7, 0.95), (1.2, 2.0), (0.4, 0.5)),
        "filing": ((0.65, 1.4), (0.38, 0.5), (0.55, 0.7)),
        "nightstand": ((0.45, 0.65), (0.4, 0.6), (0.35, 0.45)),
    }[style]
    H, W, D = rng.uniform(*H), rng.uniform(*W), rng.uniform(*D)
    base = str(rng.choice(["plinth", "legs", "none"], p=[0.4, 0.35, 0.25]))
    if style == "filing":
        base = "none"
    lift = {"plinth": rng.uniform(0.04, 0.1), "legs": rng.uniform(0.08, 0.25), "none": 0.0}[base]
    top_t = rng.uniform(0.02, 0.04)
    overhang = rng.uniform(0.0, 0.04) if style != "filing" else 0.0
    body_h = H - lift - top_t
    metal = style == "filing" or rng.uniform() < 0.1
    body_mat = draw_material(rng, "metal" if metal else str(rng.choice(["wood", "plastic"], p=[0.75, 0.25])))
    if rng.uniform() < 0.6:  # the same finish, a shade apart, so the fronts read against the carcass
        shade = float(rng.choice([0.8, 1.15]))
        front_mat = replace(body_mat, color=tuple(min(c * shade + 0.03, 1.0) for c in body_mat.color))
    else:
        front_mat = draw_material(rng, str(rng.choice(["wood", "plastic"])))

    carcass = [
        P.translate(P.box((D, W, body_h)), (0, 0, lift + body_h / 2)),
        P.translate(
            P.rounded_box((D + overhang, W + 2 * overhang, top_t), 0.005, 1), (overhang / 2, 0, H - top_t / 2)
        ),
    ]
    legs = []
    if base == "plinth":
        carcass.append(P.translate(P.box((D - 0.04, W - 0.04, lift)), (-0.01, 0, lift / 2)))
    elif base == "legs":
        r = rng.uniform(0.015, 0.03)
        inset = rng.uniform(0.02, 0.06)
        corners = [(sx * (D / 2 - inset), sy * (W / 2 - inset)) for sx in (1, -1) for sy in (1, -1)]
        splay = rng.uniform(0.0, 0.04)
        legs = [
            P.rods(
                [(x, y, lift + 0.01) for x, y in corners],
                [(x + np.sign(x) * splay, y + np.sign(y) * splay, 0.0) for x, y in corners],
                r,
                10,
            )
        ]

    # The front: a grid of columns, each a stack of drawers and / or a door.
    gap = 0.012
    z0, z1 = lift + 0.01, lift + body_h - 0.01
    cells = []  # (y0, y1, z0, z1, kind)
    if style == "wardrobe":
        n = int(rng.integers(1, 4))
        drawers = rng.uniform() < 0.35
        zd = z0 + (0.2 if drawers else 0.0)
        for a, b in _split(-W / 2, W / 2, n):
            cells.append((a, b, zd, z1, "door"))
            if drawers:
                cells.append((a, b, z0, zd, "drawer"))
    elif style in ("chest", "filing"):
        rows = int(rng.integers(2, 7)) if style == "chest" else int(rng.integers(2, 6))
        columns = 2 if style == "chest" and W > 0.9 and rng.uniform() < 0.5 else 1
        edges = np.linspace(z0, z1, rows + 1)
        if style == "chest" and rng.uniform() < 0.5:  # deeper drawers at the bottom
            w = np.linspace(1.3, 0.8, rows)
            edges = z0 + (z1 - z0) * np.concatenate([[0], np.cumsum(w) / w.sum()])
        for i in range(rows):
            splits = _split(-W / 2, W / 2, columns)
            for a, b in splits:
                cells.append((a, b, edges[i], edges[i + 1], "drawer"))
    elif style == "sideboard":
        columns = int(rng.integers(2, 5))
        for a, b in _split(-W / 2, W / 2, columns):
            kind = str(rng.choice(["door", "drawers", "mixed"]))
            if kind == "door":
                cells.append((a, b, z0, z1, "door"))
            elif kind == "drawers":
                for c, d in _split(z0, z1, int(rng.integers(2, 4))):
                    cells.append((a, b, c, d, "drawer"))
            else:
                zm = z1 - (z1 - z0) * 0.25
                cells += [(a, b, z0, zm, "door"), (a, b, zm, z1, "drawer")]
    else:  # nightstand: a drawer over a door, two drawers, or a drawer over an open shelf
        zm = z1 - (z1 - z0) * rng.uniform(0.25, 0.4)
        lower = str(rng.choice(["door", "drawer", "open"]))
        cells.append((-W / 2, W / 2, zm, z1, "drawer"))
        if lower != "open":
            cells.append((-W / 2, W / 2, z0, zm, lower))
        else:
            carcass.append(
                P.translate(P.box((0.02, W - 0.04, zm - z0 - 0.02)), (D / 2 - 0.15, 0, (z0 + zm) / 2))
            )

    handle = str(rng.choice(["knob", "bar", "pull", "lip"], p=[0.3, 0.35, 0.2, 0.15]))
    if style == "filing":
        handle = "bar"
    fronts, handles = [], []
    xf = D / 2 + 0.01
    for a, b, c, d, kind in cells:
        fronts.append(((xf, (a + b) / 2, (c + d) / 2), (0.02, b - a - gap, d - c - gap)))
        if kind == "drawer":
            hy, hz = (a + b) / 2, (c + d) / 2 + (0.25 * (d - c) if style == "filing" else 0.0)
            length = min(0.12 + 0.1 * (b - a), b - a - 0.05)
            horiz = True
        else:
            right = (a + b) / 2 < 0 or (len(cells) == 1 and rng.uniform() < 0.5)
            hy = b - 0.05 if right else a + 0.05
            hz = (c + d) / 2 if style != "wardrobe" else z0 + (z1 - z0) * 0.5
            length = min(0.4 if handle == "pull" else 0.18, (d - c) * 0.6)
            horiz = False
        if handle == "knob":
            handles.append(((xf + 0.025, hy, hz), (0.03, 0.03, 0.03)))
        elif handle in ("bar", "pull"):
            handles.append(
                ((xf + 0.025, hy, hz), (0.015, length if horiz else 0.015, 0.015 if horiz else length))
            )
        else:
            handles.append(
                (
                    (xf + 0.012, hy, d - 0.015 if kind == "drawer" else hz),
                    (0.012, (b - a) * 0.6 if horiz else 0.012, 0.012 if horiz else length),
                )
            )
    parts = [Part("carcass", P.merge(carcass), body_mat)]
    c, e = zip(*fronts, strict=True)
    parts.append(Part("fronts", P.boxes(c, e), front_mat))
    c, e = zip(*handles, strict=True)
    parts.append(Part("handles", P.boxes(c, e), draw_material(rng, "metal")))
    if legs:
        parts.append(Part("legs", P.merge(legs), draw_material(rng, str(rng.choice(["wood", "metal"])))))
    return parts


def _split(a: float, b: float, n: int) -> list[tuple[float, float]]:
    edges = np.linspace(a, b, n + 1)
    return list(zip(edges[:-1], edges[1:], strict=True))
