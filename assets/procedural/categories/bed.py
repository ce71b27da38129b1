"""Bed: a frame or base with a mattress (head at -x), maybe a headboard, footboard, pillows, duvet.

Variation: width (single to king), frame style (box divan on a plinth, wooden frame on 4 or 6
legs, low platform, bunk bed with a ladder), leg height, mattress thickness, headboard
(none, solid panel, tall upholstered, slatted, arched) and height, footboard or none, 0-3
pillows, a duvet covering part of the mattress and hanging over the sides or none.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (1.9, 2.3)  # length along x in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["divan", "legs", "platform", "bunk"], p=[0.32, 0.38, 0.2, 0.1]))
    L = rng.uniform(1.95, 2.1)
    W = float(rng.choice([0.9, 1.2, 1.4, 1.6, 1.8])) * rng.uniform(0.97, 1.03)
    if style == "bunk":
        W = rng.uniform(0.85, 1.0)
    frame_mat = draw_material(rng, str(rng.choice(["wood", "metal", "fabric"], p=[0.6, 0.2, 0.2])))
    base_h = {"divan": (0.25, 0.35), "legs": (0.12, 0.25), "platform": (0.08, 0.15), "bunk": (0.15, 0.25)}
    base_h = rng.uniform(*base_h[style])
    leg_h = rng.uniform(0.1, 0.3) if style in ("legs", "bunk") else (0.03 if style == "divan" else 0.0)
    mat_h = rng.uniform(0.15, 0.28)
    frame, legs = [], []
    levels = [0.0] + ([rng.uniform(1.0, 1.2)] if style == "bunk" else [])
    post = rng.uniform(0.04, 0.07)
    mattress, duvets, pillows = [], [], []
    for lvl in levels:
        z_base = lvl + leg_h
        if style == "divan":
            frame.append(P.translate(P.rounded_box((L, W, base_h), 0.02, 2), (0, 0, z_base + base_h / 2)))
        else:
            rail = min(base_h, 0.2)
            frame.append(
                P.boxes(
                    [(0, s * (W / 2 + 0.02), z_base + base_h - rail / 2) for s in (1, -1)],
                    (L + 0.04, 0.04, rail),
                )
            )
            frame.append(
                P.boxes(
                    [(s * (L / 2 + 0.02), 0, z_base + base_h - rail / 2) for s in (1, -1)],
                    (0.04, W + 0.08, rail),
                )
            )
            frame.append(P.translate(P.box((L, W, 0.03)), (0, 0, z_base + base_h - rail * 0.7)))
        z_mat = z_base + base_h - (0.05 if style != "divan" else 0.0)
        m = P.translate(
            P.rounded_box((L - 0.02, W - 0.04, mat_h), rng.uniform(0.02, 0.06), 3), (0, 0, z_mat + mat_h / 2)
        )
        mattress.append(m)
        top = z_mat + mat_h
        n_pillows = (
            int(rng.choice([0, 1, 2, 3], p=[0.1, 0.35, 0.45, 0.1])) if W > 1.1 else int(rng.integers(0, 2))
        )
        if W < 1.1 and n_pillows:
            n_pillows = 1
        pw = min(W / max(n_pillows, 1) - 0.05, 0.7)
        for k in range(n_pillows):
            y = (k - (n_pillows - 1) / 2) * (W / max(n_pillows, 1))
            ph = rng.uniform(0.08, 0.15)
            pillows.append(
                P.translate(
                    P.scale(P.sphere(1.0, 12), (0.22, pw / 2, ph / 2)), (-L / 2 + 0.3, y, top + ph * 0.35)
                )
            )
        if rng.uniform() < 0.75:
            cover = rng.uniform(0.55, 0.8) * L
            hang = rng.uniform(0.05, mat_h + 0.1)
            duvets.append(
                P.translate(
                    P.rounded_box((cover, W + 0.06, hang + 0.04), 0.02, 2),
                    (L / 2 - cover / 2 + 0.02, 0, top + 0.02 - hang / 2),
                )
            )
    if style in ("legs", "bunk"):
        count = 6 if (style == "legs" and W > 1.5 and rng.uniform() < 0.5) else 4
        xs = [-L / 2, L / 2] if count == 4 else [-L / 2, 0.0, L / 2]
        corners = [(x, s * (W / 2 + 0.02)) for x in xs for s in (1, -1)]
        if style == "bunk":  # tall corner posts through both levels, a guard rail, a ladder
            height = levels[-1] + leg_h + base_h + rng.uniform(0.35, 0.5)
            legs.append(P.boxes([(x, y, height / 2) for x, y in corners[:4]], (post, post, height)))
            z_rail = levels[-1] + leg_h + base_h + 0.25
            frame.append(P.translate(P.box((L * 0.7, 0.04, 0.05)), (-L * 0.15, W / 2 + 0.02, z_rail)))
            frame.append(P.translate(P.box((L, 0.04, 0.05)), (0, -W / 2 - 0.02, z_rail)))
            lx = L / 2 - 0.25
            rungs = [(lx + dx, W / 2 + 0.08, z) for z in np.arange(0.3, z_rail - 0.1, 0.28) for dx in (0,)]
            frame.append(P.boxes(rungs, (0.3, 0.03, 0.03)))
            frame.append(
                P.boxes([(lx + s * 0.15, W / 2 + 0.08, z_rail / 2) for s in (1, -1)], (0.04, 0.04, z_rail))
            )
        else:
            shape = rng.uniform()
            if shape < 0.5:
                legs.append(P.boxes([(x, y, leg_h / 2) for x, y in corners], (post, post, leg_h)))
            else:
                legs.append(
                    P.rods(
                        [(x, y, 0.0) for x, y in corners],
                        [(x, y, leg_h + 0.02) for x, y in corners],
                        post * 0.5,
                        10,
                    )
                )
    elif style == "divan":
        legs.append(P.translate(P.box((L * 0.95, W * 0.95, leg_h)), (0, 0, leg_h / 2)))

    # Headboard and footboard.
    head = str(rng.choice(["none", "panel", "tall", "slats", "arch"], p=[0.12, 0.3, 0.2, 0.2, 0.18]))
    if style == "bunk":
        head = "panel"
    top0 = leg_h + base_h + mat_h
    boards = []
    board_mat = frame_mat if rng.uniform() < 0.6 else draw_material(rng, "fabric")
    if head != "none":
        hh = top0 + {"panel": 0.35, "tall": 0.75, "slats": 0.45, "arch": 0.5}[head] * rng.uniform(0.8, 1.25)
        t = rng.uniform(0.04, 0.1) if head != "tall" else rng.uniform(0.08, 0.16)
        xh = -L / 2 - t / 2
        if head in ("panel", "tall"):
            z0 = leg_h if head == "tall" or rng.uniform() < 0.5 else top0 - 0.1
            boards.append(
                P.translate(
                    P.rounded_box((t, W + 0.1, hh - z0), rng.uniform(0.005, 0.05), 2), (xh, 0, (hh + z0) / 2)
                )
            )
        elif head == "slats":
            n = int(rng.integers(4, 10))
            ys = np.linspace(-W / 2, W / 2, n)
            boards.append(
                P.boxes([(xh, y, (hh + top0 - 0.1) / 2) for y in ys[1:-1]], (t * 0.6, 0.05, hh - top0 + 0.1))
            )
            boards.append(P.boxes([(xh, 0, hh - 0.03)], (t, W + 0.1, 0.07)))
            boards.append(P.boxes([(xh, s * (W / 2 + 0.03), hh / 2) for s in (1, -1)], (t, 0.07, hh)))
        else:  # arch: an extruded outline with a round top, standing in the yz plane
            a = np.linspace(0.0, np.pi, 16)
            rise = rng.uniform(0.1, 0.3)
            arc = np.stack([(W / 2 + 0.05) * np.cos(a), hh - rise + rise * np.sin(a)], 1)
            outline = np.vstack([[(W / 2 + 0.05, leg_h)], arc, [(-W / 2 - 0.05, leg_h)]])
            board = P.rotate(P.rotate(P.extrude(outline, t), np.pi / 2, "x"), np.pi / 2, "z")
            boards.append(P.translate(board, (xh, 0, 0)))
        if style != "bunk" and rng.uniform() < 0.45:  # footboard: a lower copy at the foot
            fh = top0 + rng.uniform(-0.05, 0.25)
            boards.append(
                P.translate(
                    P.rounded_box((t, W + 0.1, fh - leg_h), 0.01, 2), (L / 2 + t / 2, 0, (fh + leg_h) / 2)
                )
            )
    parts = [
        Part("frame", P.merge(frame), frame_mat),
        Part("mattress", P.merge(mattress), Material((0.93, 0.93, 0.9), roughness=0.9)),
    ]
    if legs:
        parts.append(Part("legs", P.merge(legs), frame_mat))
    if boards:
        parts.append(Part("headboard", P.merge(boards), board_mat))
    if pillows:
        parts.append(Part("pillows", P.merge(pillows), draw_material(rng, "fabric", texture="solid")))
    if duvets:
        parts.append(Part("duvet", P.merge(duvets), draw_material(rng, "fabric")))
    return parts
