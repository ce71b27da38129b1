"""Remote control: a slim hand-held body, long along x (the emitter end is +x), with buttons on
top.

Variation: style (TV remote with a number pad, a d-pad and rocker keys; slim media remote with
a few buttons and a round touch / click pad; air-conditioner remote with an LCD and a few
large keys), length, width, thickness, taper towards the back, corner rounding, button size,
spacing and colours.
"""

from __future__ import annotations

import numpy as np
import trimesh

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.12, 0.25)  # length in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["tv", "media", "ac"], p=[0.5, 0.3, 0.2]))
    length = {"tv": 0.2, "media": 0.14, "ac": 0.16}[style] * rng.uniform(0.9, 1.15)
    width = length * (rng.uniform(0.2, 0.28) if style != "ac" else rng.uniform(0.3, 0.38))
    t = width * rng.uniform(0.25, 0.5) if style != "media" else width * rng.uniform(0.15, 0.3)
    taper = rng.uniform(0.75, 1.0)  # back width over front width
    outline = _outline(length, width, taper, width * rng.uniform(0.15, 0.45))
    body = P.translate(P.extrude(outline, t), (0, 0, t / 2))
    top = t + 0.0004
    shell = (
        draw_material(rng, "plastic")
        if rng.uniform() < 0.4
        else Material(tuple(float(c) for c in np.full(3, rng.choice([0.08, 0.15, 0.75, 0.9]))), roughness=0.5)
    )
    key = draw_material(rng, "plastic") if rng.uniform() < 0.4 else Material((0.3, 0.3, 0.32), roughness=0.6)
    parts = [Part("body", body, shell)]
    x = length / 2.0  # a cursor walking from the front end back along the top
    b = width * rng.uniform(0.1, 0.14)  # button radius scale
    power = P.translate(P.cylinder(b * 0.9, 0.003, 16), (x - b * 2.2, width * 0.28, top))
    parts.append(Part("power", power, Material((0.8, 0.1, 0.08), roughness=0.4)))
    lens = P.translate(P.box((0.004, width * 0.4, t * 0.5)), (x, 0, t * 0.5))
    parts.append(Part("emitter", lens, Material((0.1, 0.02, 0.02), roughness=0.1)))
    x -= b * 4.0
    buttons, pads = [], []
    if style == "ac":
        lcd_l = length * rng.uniform(0.25, 0.35)
        lcd = P.translate(P.box((lcd_l, width * 0.75, 0.002)), (x - lcd_l / 2, 0, top))
        parts.append(Part("display", lcd, Material((0.55, 0.65, 0.55), roughness=0.2)))
        x -= lcd_l + b * 1.5
        rows = int(rng.integers(2, 4))
        buttons.append(_grid(x, rows, 2, b * 2.8, width * 0.42, b * 1.0, top, rng.uniform() < 0.5))
    elif style == "media":
        pad_r = width * rng.uniform(0.3, 0.42)
        x -= pad_r
        pads.append(P.translate(P.cylinder(pad_r, 0.002, 24), (x, 0, top)))
        if rng.uniform() < 0.7:
            pads.append(
                P.translate(
                    P.torus(pad_r * 0.9, 0.0012, major_segments=24, minor_segments=6), (x, 0, top + 0.001)
                )
            )
        x -= pad_r + b * 2.0
        n = int(rng.integers(2, 5))
        buttons.append(_grid(x, (n + 1) // 2, 2, b * 2.6, width * 0.45, b * 0.9, top, False))
    else:
        # D-pad: a ring and a centre button.
        ring_r = width * rng.uniform(0.26, 0.34)
        x -= ring_r
        pads.append(
            P.translate(
                P.torus(ring_r * 0.75, ring_r * 0.22, major_segments=24, minor_segments=8), (x, 0, top)
            )
        )
        buttons.append(P.translate(P.cylinder(ring_r * 0.35, 0.004, 16), (x, 0, top)))
        x -= ring_r + b * 1.8
        # Rockers (volume, channel) on either side.
        if rng.uniform() < 0.7:
            rock = P.rounded_box((b * 5.0, b * 1.6, 0.004), b * 0.7, 2)
            for s in (1, -1):
                buttons.append(P.translate(rock, (x - b * 2.5, s * width * 0.3, top)))
            x -= b * 6.0
        rows = int(rng.integers(3, 5))
        buttons.append(_grid(x, rows, 3, b * 2.3, width * 0.6, b * 0.8, top, rng.uniform() < 0.4))
    parts.append(Part("buttons", P.merge(buttons), key))
    if pads:
        parts.append(
            Part("pad", P.merge(pads), draw_material(rng, "plastic") if rng.uniform() < 0.5 else key)
        )
    return parts


def _outline(length: float, width: float, taper: float, radius: float) -> np.ndarray:
    """A rounded outline, ``width`` wide at the front (+x) and ``taper * width`` at the back."""
    r = min(radius, taper * width / 2 * 0.95)
    box = P.rounded_rectangle(length, width, r, 4)
    scale_y = taper + (1.0 - taper) * (box[:, 0] / length + 0.5)
    return np.stack([box[:, 0], box[:, 1] * scale_y], 1)


def _grid(
    x0: float, rows: int, cols: int, pitch_x: float, span_y: float, r: float, z: float, square: bool
) -> trimesh.Trimesh:
    """``rows`` x ``cols`` buttons starting at ``x0`` and going back (-x)."""
    key = P.rounded_box((r * 1.6, r * 2.0, 0.003), r * 0.4, 1) if square else P.cylinder(r, 0.003, 12)
    ys = np.linspace(-span_y / 2, span_y / 2, cols) if cols > 1 else np.zeros(1)
    gx, gy = np.meshgrid(x0 - pitch_x * np.arange(rows) - r, ys, indexing="ij")
    return P.tile(key, np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)], 1))
