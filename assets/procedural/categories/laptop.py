"""Laptop: a base with a keyboard plate (keys or a flat deck) and a touchpad, and a lid with a
screen in a bezel, hinged at the back (-x) and open towards the user (+x).

Variation: width-to-depth ratio, base and lid thickness, opening angle (95-140 degrees), bezel
width, keyboard layout (rows and columns of keys, with or without a number pad) or a flat
plate, touchpad size or none, hinge style (full-width bar or two barrels), colours.
"""

from __future__ import annotations

import numpy as np
import trimesh

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material

SIZE_RANGE = (0.28, 0.42)  # width (y) in metres
SIZE_AXIS = "y"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    w = 0.34
    d = w * rng.uniform(0.62, 0.75)
    t = rng.uniform(0.012, 0.024)
    lid_t = rng.uniform(0.004, 0.009)
    corner = rng.uniform(0.003, 0.012)
    shell = _shell_material(rng)
    base = P.translate(P.rounded_box((d, w, t), corner, 2), (0, 0, t / 2.0))

    # Keyboard in the rear part of the deck, touchpad in front of it.
    margin = w * rng.uniform(0.04, 0.08)
    kb_d = d * rng.uniform(0.4, 0.5)
    kb_x = -d / 2.0 + d * 0.06 + kb_d / 2.0
    kb_w = w - 2 * margin
    dark = Material((0.08, 0.08, 0.09), roughness=0.6) if rng.uniform() < 0.8 else shell
    plate = P.translate(P.box((kb_d, kb_w, 0.001)), (kb_x, 0, t + 0.0005))
    parts = [Part("base", base, shell)]
    if rng.uniform() < 0.85:
        rows = int(rng.integers(5, 7))
        cols = int(rng.integers(12, 15)) + (4 if rng.uniform() < 0.25 else 0)
        pitch_x, pitch_y = kb_d / rows, kb_w / cols
        key = P.box((pitch_x * 0.8, pitch_y * 0.8, 0.0016))
        gx, gy = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
        offsets = np.stack(
            [
                kb_x - kb_d / 2 + (gx.ravel() + 0.5) * pitch_x,
                -kb_w / 2 + (gy.ravel() + 0.5) * pitch_y,
                np.full(gx.size, t + 0.0018),
            ],
            1,
        )
        space_bar = (gx.ravel() == rows - 1) & (np.abs(gy.ravel() - cols / 2) < cols * 0.2)
        keys = P.tile(key, offsets[~space_bar])
        space = P.translate(
            P.box((pitch_x * 0.8, cols * 0.4 * pitch_y, 0.0016)),
            (kb_x + kb_d / 2 - pitch_x / 2, 0, t + 0.0018),
        )
        parts.append(Part("keyboard", P.merge([plate, keys, space]), dark))
    else:
        parts.append(Part("keyboard", plate, dark))
    if rng.uniform() < 0.9:
        pad_d = (d / 2.0 - (kb_x + kb_d / 2.0)) * rng.uniform(0.6, 0.8)
        pad_w = min(pad_d * rng.uniform(1.3, 2.2), w * 0.5)
        pad_x = kb_x + kb_d / 2.0 + (d / 2.0 - kb_x - kb_d / 2.0) / 2.0
        pad = P.translate(P.rounded_box((pad_d, pad_w, 0.001), 0.003, 1), (pad_x, 0, t + 0.0005))
        pad_color = tuple(c * 0.85 for c in shell.color)
        parts.append(Part("touchpad", pad, Material(pad_color, roughness=0.3, metallic=shell.metallic)))

    # Lid: built closed over the base, then opened about the hinge line (x = -d/2, z = t).
    lid_d = d * rng.uniform(0.92, 0.99)
    lid = P.translate(
        P.rounded_box((lid_d, w, lid_t), corner, 2), (-d / 2 + lid_d / 2, 0, t + lid_t / 2 + 0.001)
    )
    bezel = rng.uniform(0.006, 0.02)
    screen = P.box((lid_d - 2 * bezel - bezel * rng.uniform(0.0, 1.5), w - 2 * bezel, 0.001))
    screen = P.translate(screen, (-d / 2 + lid_d / 2 + bezel * 0.3, 0, t + 0.0006))
    angle = np.radians(rng.uniform(95.0, 140.0))
    hinge = (-d / 2.0, 0.0, t)

    def opened(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
        return P.rotate(mesh, -angle, "y", about=hinge)

    parts.append(Part("lid", opened(lid), shell))
    parts.append(Part("screen", opened(screen), Material((0.05, 0.07, 0.1), roughness=0.05, metallic=0.1)))
    if rng.uniform() < 0.5:
        barrel = P.rotate(P.cylinder(t * 0.35, w * 0.9, 16), np.pi / 2, "x")
    else:
        barrel = P.merge(
            [
                P.translate(P.rotate(P.cylinder(t * 0.35, w * 0.12, 12), np.pi / 2, "x"), (0, s * w * 0.3, 0))
                for s in (1, -1)
            ]
        )
    parts.append(Part("hinge", P.translate(barrel, (-d / 2 + t * 0.1, 0, t)), dark))
    return parts


# Laptop finishes: silver, space grey, black, white, midnight blue, rose gold.
_SHELLS = (
    (0.78, 0.79, 0.8),
    (0.42, 0.43, 0.45),
    (0.1, 0.1, 0.11),
    (0.93, 0.93, 0.92),
    (0.15, 0.2, 0.32),
    (0.85, 0.68, 0.62),
)


def _shell_material(rng: np.random.Generator) -> Material:
    color = np.clip(np.asarray(_SHELLS[rng.integers(len(_SHELLS))]) * rng.uniform(0.9, 1.08), 0.0, 1.0)
    metal = rng.uniform() < 0.6
    return Material(
        tuple(color),
        roughness=float(rng.uniform(0.2, 0.5)),
        metallic=float(rng.uniform(0.6, 0.9)) if metal else 0.0,
    )
