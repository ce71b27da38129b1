"""Lamp: a table lamp (turned base, stem, fabric shade), a floor lamp (disc base, tall pole,
shade or uplight bowl), an articulated desk lamp (base, two arms, conical head) or an arc floor
lamp (heavy base, curved arm, hanging dome).

Variation: style; base shape (ball, vase, column, disc, block); stem and pole length and
thickness; shade shape (drum, cone, bell, dome) and proportions; arm lengths and angles; finial.
Coaxial styles are continuously symmetric about z; desk and arc lamps have no symmetry.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.35, 1.8)  # height in metres (desk lamp to floor lamp)
SIZE_AXIS = "z"

_SEG = 32


def SYMMETRY(parts: list[Part]) -> Symmetry:  # the library reads this name
    return Symmetry.none() if any(p.name.startswith("arm") for p in parts) else Symmetry.continuous("z")


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["table", "floor", "desk", "arc"], p=[0.35, 0.25, 0.25, 0.15]))
    return {"table": _table, "floor": _floor, "desk": _desk, "arc": _arc}[style](rng)


def _shade(rng, r_bottom: float, r_top: float, height: float, thickness: float = 0.004):
    """An open lathed shell from z = 0 (bottom rim) to ``height``."""
    bulge = rng.uniform(0.0, 0.15) if rng.uniform() < 0.3 else 0.0
    z = np.linspace(0.0, height, 6)
    t = z / height
    r = r_bottom + (r_top - r_bottom) * t + bulge * r_bottom * np.sin(np.pi * t)
    outer = np.stack([r, z], 1)
    inner = np.stack([r - thickness, z], 1)[::-1]
    return P.lathe(np.vstack([outer, inner]), _SEG, closed=True)


def _bulb_material() -> Material:
    return Material((1.0, 0.96, 0.8), roughness=0.2)


def _table(rng) -> list[Part]:
    base_h = rng.uniform(0.12, 0.3)
    base_r = rng.uniform(0.06, 0.12)
    kind = str(rng.choice(["ball", "vase", "column", "disc"]))
    if kind == "ball":
        t = np.linspace(-np.pi / 2 + 0.3, np.pi / 2 - 0.2, 10)
        prof = [(base_r * 0.6, 0.0)] + [(base_r * np.cos(a), base_h / 2 * (1 + np.sin(a))) for a in t]
    elif kind == "vase":
        z = np.linspace(0.0, base_h, 10)
        prof = [(base_r * (0.6 + 0.4 * np.sin(np.pi * (0.15 + 0.75 * zi / base_h))), zi) for zi in z]
    elif kind == "column":
        prof = [(base_r, 0.0), (base_r, 0.02), (base_r * 0.4, 0.03), (base_r * 0.4, base_h)]
    else:
        base_h = 0.03
        prof = [(base_r * 1.3, 0.0), (base_r * 1.3, base_h)]
    prof = [(0.0, 0.0), *prof, (0.0, prof[-1][1])]
    base = P.lathe(prof, _SEG)
    top = prof[-2][1]
    stem_h = {"column": rng.uniform(0.03, 0.1), "disc": rng.uniform(0.25, 0.45)}.get(
        kind, rng.uniform(0.08, 0.3)
    )
    stem = P.translate(P.cylinder(0.008, stem_h, 12), (0, 0, top + stem_h / 2.0))
    shade_h = rng.uniform(0.16, 0.3)
    r_bot = max(shade_h * rng.uniform(0.6, 1.0), base_r * 1.3)
    r_top = r_bot * rng.uniform(0.55, 1.0)
    shade_z = max(top + stem_h - shade_h * rng.uniform(0.25, 0.45), top + 0.03)  # base stays visible
    parts = [
        Part("base", base, draw_material(rng, str(rng.choice(["ceramic", "metal", "wood"])))),
        Part("stem", stem, draw_material(rng, "metal")),
        Part(
            "shade",
            P.translate(_shade(rng, r_bot, r_top, shade_h), (0, 0, shade_z)),
            draw_material(rng, "fabric"),
        ),
    ]
    if rng.uniform() < 0.5:
        finial = P.translate(P.sphere(0.012, 12), (0, 0, shade_z + shade_h + 0.015))
        parts.append(
            Part(
                "finial",
                P.merge([finial, P.translate(P.cylinder(0.004, 0.03, 8), (0, 0, shade_z + shade_h))]),
                draw_material(rng, "metal"),
            )
        )
    return parts


def _floor(rng) -> list[Part]:
    height = rng.uniform(1.4, 1.8)
    base_r = rng.uniform(0.13, 0.2)
    base_h = rng.uniform(0.02, 0.05)
    base = P.lathe(
        [(0, 0), (base_r, 0), (base_r, base_h), (base_r * 0.3, base_h * 1.8), (0, base_h * 1.8)], _SEG
    )
    pole_r = rng.uniform(0.008, 0.016)
    metal = draw_material(rng, "metal")
    parts = [Part("base", base, metal)]
    if rng.uniform() < 0.65:  # shade on top
        shade_h = rng.uniform(0.22, 0.38)
        r_bot = shade_h * rng.uniform(0.65, 1.0)
        r_top = r_bot * rng.uniform(0.6, 1.0)
        shade_z = height - shade_h
        pole = P.translate(
            P.cylinder(pole_r, shade_z + shade_h * 0.4, 12), (0, 0, (shade_z + shade_h * 0.4) / 2)
        )
        parts.append(Part("pole", pole, metal))
        parts.append(
            Part(
                "shade",
                P.translate(_shade(rng, r_bot, r_top, shade_h), (0, 0, shade_z)),
                draw_material(rng, "fabric"),
            )
        )
    else:  # torchiere: an uplight bowl
        bowl_r = rng.uniform(0.15, 0.25)
        bowl_h = bowl_r * rng.uniform(0.35, 0.6)
        pole = P.translate(P.cylinder(pole_r, height - bowl_h, 12), (0, 0, (height - bowl_h) / 2))
        a = np.linspace(0.0, np.pi / 2, 8)
        outer = np.stack([bowl_r * np.sin(a) + 0.01, bowl_h * (1 - np.cos(a))], 1)
        inner = (outer - [0.005, -0.004])[::-1]
        bowl = P.lathe(np.vstack([outer, inner]), _SEG, closed=True)
        parts.append(Part("pole", pole, metal))
        parts.append(
            Part(
                "shade",
                P.translate(bowl, (0, 0, height - bowl_h)),
                draw_material(rng, str(rng.choice(["glass", "metal", "plastic"]))),
            )
        )
    return parts


def _head(rng, length: float):
    """A conical reflector opening towards +z from its apex at the origin, with a bulb."""
    r = length * rng.uniform(0.45, 0.8)
    z = np.linspace(0.0, length, 6)
    shape = rng.uniform(0.5, 1.0)  # < 1: a rounded dome, 1: a straight cone
    rr = 0.012 + (r - 0.012) * (z / length) ** shape
    outer = np.stack([rr, z], 1)
    inner = np.stack([rr - 0.003, z], 1)[::-1]
    shell = P.lathe(np.vstack([[(0.0, -0.01)], outer, inner, [(0.0, 0.004)]]), _SEG)
    bulb = P.translate(P.sphere(r * 0.4, 12), (0, 0, length * 0.55))
    return shell, bulb


def _desk(rng) -> list[Part]:
    body = draw_material(rng, str(rng.choice(["metal", "plastic"])))
    base_r = rng.uniform(0.07, 0.11)
    if rng.uniform() < 0.6:
        base = P.lathe([(0, 0), (base_r, 0), (base_r, 0.02), (base_r * 0.6, 0.035), (0, 0.035)], _SEG)
    else:
        base = P.translate(P.rounded_box((base_r * 2.2, base_r * 1.6, 0.03), 0.008, 2), (0, 0, 0.015))
    l1, l2 = rng.uniform(0.2, 0.35), rng.uniform(0.2, 0.35)
    a1 = np.radians(rng.uniform(-25.0, 20.0))  # lower arm tilt from vertical, + leans forward
    a2 = np.radians(rng.uniform(20.0, 80.0))  # upper arm angle above horizontal
    j0 = np.array([0.0, 0.0, 0.045])
    j1 = j0 + l1 * np.array([np.sin(a1), 0.0, np.cos(a1)])
    j2 = j1 + l2 * np.array([np.cos(a2) * 1.0, 0.0, -np.sin(a2) * 0.3 + 0.1])
    r = rng.uniform(0.006, 0.011)
    twin = rng.uniform() < 0.5  # parallel rods (spring-balanced style)
    arms = []
    for a, b in ((j0, j1), (j1, j2)):
        if twin:
            arms += [P.rod(a + [0, s * 0.012, 0], b + [0, s * 0.012, 0], r * 0.6, 8) for s in (1, -1)]
        else:
            arms.append(P.rod(a, b, r, 10))
    joints = P.merge([P.translate(P.sphere(r * 1.8, 10), j) for j in (j0, j1, j2)])
    shell, bulb = _head(rng, rng.uniform(0.09, 0.16))
    tilt = np.radians(rng.uniform(140.0, 180.0))  # head opening points down-forward
    shell = P.translate(P.rotate(shell, tilt, "y"), j2)
    bulb = P.translate(P.rotate(bulb, tilt, "y"), j2)
    return [
        Part("base", base, body),
        Part("arm", P.merge(arms), body),
        Part("joints", joints, draw_material(rng, "metal")),
        Part("head", shell, body if rng.uniform() < 0.6 else draw_material(rng, "plastic")),
        Part("bulb", bulb, _bulb_material()),
    ]


def _arc(rng) -> list[Part]:
    reach = rng.uniform(0.9, 1.5)
    height = rng.uniform(1.6, 2.0)
    metal = draw_material(rng, "metal")
    if rng.uniform() < 0.5:
        base = P.translate(P.box((0.3, 0.22, 0.06)), (0, 0, 0.03))
    else:
        base = P.lathe([(0, 0), (0.2, 0), (0.19, 0.05), (0, 0.06)], _SEG)
    t = np.linspace(0.0, 1.0, 24)
    x = reach * (1 - np.cos(np.pi / 2 * t)) ** rng.uniform(0.8, 1.4)
    z = 0.06 + (height - 0.06) * np.sin(np.pi * 0.75 * t) / np.sin(np.pi * 0.75)
    path = np.stack([x, np.zeros_like(x), z], 1)
    arm = P.sweep(path, rng.uniform(0.01, 0.016), 10)
    dome_r = rng.uniform(0.15, 0.25)
    a = np.linspace(0.0, np.pi / 2, 8)
    outer = np.stack([dome_r * np.sin(a), dome_r * 0.8 * np.cos(a)], 1)
    inner = (outer * 0.96)[::-1]
    dome = P.lathe(np.vstack([outer, inner[:-1], [(0.0, inner[-1][1])]]), _SEG)
    end = path[-1]
    hang = rng.uniform(0.1, 0.25)
    dome = P.translate(dome, (end[0], 0, end[2] - hang - dome_r * 0.8))
    cord = P.rod(end, end - [0, 0, hang], 0.004, 6)
    bulb = P.translate(P.sphere(dome_r * 0.3, 12), (end[0], 0, end[2] - hang - dome_r * 0.7))
    return [
        Part("base", base, draw_material(rng, str(rng.choice(["metal", "ceramic"])))),
        Part("arm", P.merge([arm, cord]), metal),
        Part("shade", dome, draw_material(rng, str(rng.choice(["metal", "plastic"])))),
        Part("bulb", bulb, _bulb_material()),
    ]
