"""Earphone: over-ear headphones (two cups on a headband over the top, ears along y) or a pair of
in-ear buds on a Y cable ending in a plug.

Variation: style (closed over-ear cups, small on-ear pads, in-ear buds with a cable); cup shape
(round or oval, flat or domed), cup size and thickness, cushion thickness, headband width,
height and padding, yokes or a band straight into the cups; bud size, stem length, cable sag and
length, splitter and plug sizes; finishes.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.14, 0.3)  # largest extent in metres
SIZE_AXIS = "max"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["over", "on", "buds"], p=[0.45, 0.25, 0.3]))
    return _buds(rng) if style == "buds" else _headphones(rng, style)


def _headphones(rng: np.random.Generator, style: str) -> list[Part]:
    half = rng.uniform(0.075, 0.09)  # half the distance between the cups' inner faces
    cup_r = rng.uniform(0.045, 0.06) if style == "over" else rng.uniform(0.03, 0.04)
    oval = rng.uniform(1.0, 1.35) if style == "over" else 1.0
    depth = rng.uniform(0.025, 0.045)
    pad = rng.uniform(0.012, 0.025)
    cup_z = 0.0
    body = draw_material(rng, str(rng.choice(["plastic", "metal"], p=[0.75, 0.25])))
    cushion = (
        Material((0.06, 0.06, 0.06), roughness=0.9) if rng.uniform() < 0.7 else draw_material(rng, "fabric")
    )
    cups, pads = [], []
    dome = rng.uniform() < 0.5
    for s in (1, -1):
        shell = (
            P.cylinder(cup_r, depth, 24)
            if not dome
            else P.scale(P.sphere(1.0, 16), (cup_r, cup_r, depth * 0.8))
        )
        shell = P.scale(shell, (1.0, oval, 1.0)) if oval > 1 else shell
        shell = P.rotate(shell, np.pi / 2, "x")  # axis z -> y
        shell = P.rotate(shell, np.pi / 2, "y")  # keep the oval's long axis vertical
        cups.append(P.translate(shell, (0, s * (half + pad + depth / 2), cup_z)))
        ring = P.torus(cup_r * 0.8, pad / 2, major_segments=24, minor_segments=8)
        ring = P.scale(ring, (1.0, oval, 1.0)) if oval > 1 else ring
        ring = P.rotate(P.rotate(ring, np.pi / 2, "x"), np.pi / 2, "y")
        pads.append(P.translate(ring, (0, s * (half + pad / 2), cup_z)))
    top = cup_r * oval
    parts = [Part("cups", P.merge(cups), body), Part("cushions", P.merge(pads), cushion)]

    # Headband: a semi-ellipse in the yz plane from cup to cup, a rectangular section.
    width = half + pad + depth / 2
    rise = rng.uniform(0.11, 0.16)
    yokes = rng.uniform() < 0.5
    z_end = cup_z + top + (0.015 if yokes else -0.005)
    a = np.linspace(0.0, np.pi, 25)
    spread = width * rng.uniform(1.0, 1.15)
    path = np.stack([np.zeros_like(a), spread * np.cos(a), z_end + rise * np.sin(a)], 1)
    path[:, 1] = np.clip(path[:, 1], -width, width)
    band_w = rng.uniform(0.02, 0.04)
    section = P.rounded_rectangle(band_w, rng.uniform(0.005, 0.01), 0.003, 2)
    band = P.sweep(path, section)
    band_mat = body if rng.uniform() < 0.6 else draw_material(rng, "metal")
    pieces = [band]
    if yokes:  # forks from the band ends down to the cups' centres
        for s in (1, -1):
            y = s * width
            pieces.append(P.rod((0, y, z_end + 0.01), (0, y, cup_z + top * 0.3), 0.004, 8))
            fork = P.torus(top * 0.85, 0.004, arc=np.pi, major_segments=12, minor_segments=6)
            fork = P.rotate(fork, np.pi / 2, "x")  # arc in the xz plane, over the top of the cup
            pieces.append(P.translate(fork, (0, y, cup_z)))
    parts.append(Part("headband", P.merge(pieces), band_mat))
    if rng.uniform() < 0.5:  # a padded cushion under the top of the band
        b = np.linspace(0.3 * np.pi, 0.7 * np.pi, 10)
        inner = np.stack([np.zeros_like(b), spread * np.cos(b) * 0.97, z_end + (rise - 0.01) * np.sin(b)], 1)
        parts.append(Part("band_pad", P.sweep(inner, band_w * 0.35, 10), cushion))
    return parts


def _buds(rng: np.random.Generator) -> list[Part]:
    bud_r = rng.uniform(0.007, 0.011)
    stem = rng.uniform(0.0, 0.025)
    apart = rng.uniform(0.05, 0.09)
    split_z = -rng.uniform(0.08, 0.13)
    plug_z = split_z - rng.uniform(0.08, 0.14)
    body = draw_material(rng, "plastic")
    buds, tips, cables = [], [], []
    cable_r = rng.uniform(0.0012, 0.002)
    for s in (1, -1):
        c = np.array([0.0, s * apart / 2, 0.0])
        buds.append(P.translate(P.sphere(bud_r, 14), c))
        nozzle = P.align(P.frustum(bud_r * 0.55, bud_r * 0.45, bud_r * 0.8, 12), (0.3, s * 1.0, 0.2))
        tips.append(P.translate(nozzle, c + np.array([0.1, s * 1.0, 0.1]) * bud_r))
        bottom = c - (0, 0, bud_r + stem)
        if stem > 0:
            buds.append(
                P.translate(P.cylinder(bud_r * 0.4, stem + bud_r, 10), c - (0, 0, (stem + bud_r) / 2))
            )
        # A sagging cable from the bud down to the splitter.
        t = np.linspace(0.0, 1.0, 14)[:, None]
        end = np.array([0.0, 0.0, split_z])
        mid = (bottom + end) / 2 + (rng.uniform(-0.02, 0.02), s * rng.uniform(0.0, 0.02), 0)
        curve = (1 - t) ** 2 * bottom + 2 * (1 - t) * t * mid + t**2 * end
        cables.append(P.sweep(curve, cable_r, 6))
    t = np.linspace(0.0, 1.0, 14)
    wiggle = rng.uniform(0.005, 0.03)
    tail = np.stack(
        [wiggle * np.sin(2 * np.pi * t), 0.3 * wiggle * np.sin(np.pi * t), split_z + (plug_z - split_z) * t],
        1,
    )
    cables.append(P.sweep(tail, cable_r * 1.2, 6))
    splitter = P.translate(P.cylinder(cable_r * 3.5, 0.015, 10), (0, 0, split_z))
    plug = P.translate(P.cylinder(0.0045, 0.025, 12), (tail[-1, 0], tail[-1, 1], plug_z - 0.012))
    pin = P.translate(P.cylinder(0.0018, 0.015, 8), (tail[-1, 0], tail[-1, 1], plug_z - 0.032))
    remote = []
    if rng.uniform() < 0.4:
        z = (split_z + 0.0) / 2
        remote.append(P.translate(P.rounded_box((0.006, 0.008, 0.025), 0.002, 2), (0, -apart / 2 * 0.5, z)))
    return [
        Part("buds", P.merge(buds), body),
        Part("ear_tips", P.merge(tips), Material((0.15, 0.15, 0.15), roughness=0.9)),
        Part(
            "cable",
            P.merge(cables + [splitter] + remote),
            body if rng.uniform() < 0.6 else draw_material(rng, "rubber"),
        ),
        Part("plug", P.merge([plug]), body),
        Part("pin", pin, draw_material(rng, "metal")),
    ]
