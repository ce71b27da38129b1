"""Bottle: a lathed body with a shoulder and a neck, a closure, and often a paper label.

Variation: style (wine bottle with a long neck and high or sloping shoulder, squat beer bottle,
plastic water / soda bottle with ribs and a screw cap, wide-mouthed jar-like bottle, flask with
a bulbous body), body radius, shoulder height and steepness, neck length and width, closure
(cork, crown cap, screw cap, swing-top stopper), label height and position, glass colour.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.2, 0.35)  # height in metres
SIZE_AXIS = "z"
SYMMETRY = Symmetry.continuous("z")

_HEIGHT = 0.3
_GLASS = {
    "green": (0.12, 0.33, 0.12),
    "dark green": (0.05, 0.18, 0.07),
    "brown": (0.36, 0.18, 0.05),
    "clear": (0.78, 0.84, 0.86),
    "blue": (0.12, 0.25, 0.55),
}


# Per style, the ranges of the body radius, shoulder height and neck height (as fractions of the
# height) and of the neck radius (a fraction of the body radius; of the height for a flask).
_PROPORTIONS = {
    "wine": ((0.11, 0.15), (0.55, 0.7), (0.72, 0.82), (0.3, 0.38)),
    "beer": ((0.12, 0.16), (0.5, 0.6), (0.7, 0.8), (0.33, 0.42)),
    "water": ((0.13, 0.2), (0.65, 0.8), (0.85, 0.92), (0.35, 0.5)),
    "jar": ((0.2, 0.28), (0.75, 0.85), (0.87, 0.92), (0.6, 0.8)),
    "flask": ((0.2, 0.3), (0.45, 0.6), (0.7, 0.8), (0.04, 0.06)),
}


def build(rng: np.random.Generator) -> list[Part]:
    h = _HEIGHT
    style = str(rng.choice(["wine", "beer", "water", "jar", "flask"], p=[0.3, 0.2, 0.25, 0.1, 0.15]))
    radius, shoulder, neck, neck_radius = _PROPORTIONS[style]
    r = h * rng.uniform(*radius)
    z_sh, z_neck = h * rng.uniform(*shoulder), h * rng.uniform(*neck)
    r_neck = (h if style == "flask" else r) * rng.uniform(*neck_radius)  # a flask's neck is narrow
    z_top = h * 0.97
    if style == "flask":  # a round belly cut flat at the bottom, then the neck
        t = np.linspace(-1.1, 1.25, 12)
        zc = z_sh / 2.0
        belly = np.stack([r * np.cos(t), zc + zc * np.sin(t) / np.sin(1.1)], 1)
        profile = [(0.0, 0.0), *[tuple(p) for p in belly], (r_neck, z_neck)]
    else:
        profile = [(0.0, 0.0), (r * 0.92, 0.0), (r, 0.02 * h)]
        ribs = style == "water" and rng.uniform() < 0.6
        zs = np.linspace(0.02 * h, z_sh, 9)
        rs = np.full_like(zs, r)
        if ribs:
            rs = r * (1.0 - 0.05 * (np.arange(len(zs)) % 2))
        profile += [(float(a), float(b)) for a, b in zip(rs[1:], zs[1:], strict=True)]
        # Shoulder: a quarter-sine from the body to the neck; its steepness varies.
        power = rng.uniform(0.6, 1.6)
        t = np.linspace(0.0, 1.0, 8)[1:]
        rr = r_neck + (r - r_neck) * np.cos(0.5 * np.pi * t) ** power
        profile += [(float(a), float(b)) for a, b in zip(rr, z_sh + (z_neck - z_sh) * t, strict=True)]
    lip = r_neck * rng.uniform(1.05, 1.2)
    profile += [(r_neck, z_top - 0.03 * h), (lip, z_top - 0.025 * h), (lip, z_top), (0.0, z_top)]
    body = P.lathe(np.asarray(profile), segments=32)

    if style in ("water", "jar"):
        glass = draw_material(rng, "plastic") if rng.uniform() < 0.3 else _glass(rng)
    else:
        glass = _glass(rng)
    parts = [Part("body", body, glass)]

    closure = str(rng.choice(["cork", "crown", "screw", "stopper"], p=[0.25, 0.25, 0.35, 0.15]))
    if style in ("water", "jar"):
        closure = "screw"
    if closure == "cork":
        cap = P.translate(P.cylinder(r_neck * 0.9, 0.04 * h, 16), (0, 0, z_top + 0.01 * h))
        cap_material = draw_material(rng, "wood")
    elif closure == "crown":
        cap = P.translate(P.cylinder(lip * 1.02, 0.025 * h, 16), (0, 0, z_top))
        cap_material = draw_material(rng, "metal")
    elif closure == "screw":
        ch = h * rng.uniform(0.04, 0.08)
        cap = P.translate(P.cylinder(lip * 1.08, ch, 20), (0, 0, z_top - 0.02 * h + ch / 2.0))
        cap_material = draw_material(rng, "plastic")
    else:
        cap = P.translate(P.sphere(r_neck * 1.1, 12), (0, 0, z_top + 0.02 * h))
        cap_material = draw_material(rng, "ceramic")
    parts.append(Part("cap", cap, cap_material))

    if style != "flask" and rng.uniform() < 0.75:
        z0 = h * rng.uniform(0.12, 0.3)
        z1 = min(z_sh - 0.02 * h, z0 + h * rng.uniform(0.12, 0.35))
        label = P.translate(P.cylinder(r * 1.012, z1 - z0, 32, inner_radius=r * 0.97), (0, 0, (z0 + z1) / 2))
        parts.append(Part("label", label, draw_material(rng, str(rng.choice(["ceramic", "fabric"])))))
    return parts


def _glass(rng: np.random.Generator) -> Material:
    color = _GLASS[list(_GLASS)[rng.integers(len(_GLASS))]]
    return Material(color, roughness=float(rng.uniform(0.02, 0.1)), metallic=0.0)
