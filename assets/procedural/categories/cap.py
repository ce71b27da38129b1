"""Cap: a crown over the head (z up), and for a baseball cap a visor towards +x.

Variation: style (baseball cap with a curved or flat visor and a top button, knitted beanie
with or without a folded cuff and a pom-pom, bucket hat with a sloping all-round brim, flat
newsboy cap with a short visor); crown height and roundness, head size and oval, visor length,
width, droop and tilt, cuff height, brim width and slope, colours (solid, two-tone crown and
visor, stripes on knit).
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (0.18, 0.32)  # largest extent in metres
SIZE_AXIS = "max"


def SYMMETRY(parts: list[Part]) -> Symmetry:  # noqa: N802 - the contract's name
    """A visor breaks every rotation; a beanie or bucket hat is round about z."""
    return Symmetry.none() if "visor" in {p.name for p in parts} else Symmetry.continuous("z")


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["baseball", "beanie", "bucket", "flat"], p=[0.4, 0.3, 0.18, 0.12]))
    r = rng.uniform(0.085, 0.1)  # head radius
    fabric = draw_material(rng, "fabric")
    parts = []
    if style == "baseball":
        h = r * rng.uniform(0.9, 1.25)
        power = rng.uniform(0.5, 0.9)  # lower: boxier crown
        t = np.linspace(0.0, np.pi / 2, 12)
        profile = [(0.0, 0.0)] + [(r * np.cos(a) ** power, h * np.sin(a)) for a in t]
        profile[-1] = (0.0, h)
        crown = P.scale(P.lathe(np.asarray(profile), segments=32), (1.1, 1.0, 1.0))
        parts.append(Part("crown", crown, fabric))
        length = r * rng.uniform(0.7, 1.05)
        half = r * rng.uniform(0.8, 0.95)
        a = np.linspace(-np.pi / 2, np.pi / 2, 17)
        outline = np.stack([length * np.cos(a), half * np.sin(a)], 1)
        outline = np.vstack([outline, [(-r * 0.2, half * 0.95), (-r * 0.2, -half * 0.95)]])
        visor = P.extrude(outline[::-1], 0.005)
        v = visor.vertices.copy()
        curve = rng.uniform(0.0, 1.6)  # 0: flat brim
        v[:, 2] -= curve * (v[:, 1] / half) ** 2 * r * 0.18
        tilt = np.radians(rng.uniform(5, 20))
        v[:, 2] -= np.clip(v[:, 0], 0, None) * np.sin(tilt)
        v[:, 0] += r * 1.1 * 0.75
        visor = P._mesh(v, visor.faces)
        visor_mat = fabric if rng.uniform() < 0.6 else draw_material(rng, "fabric", texture="solid")
        parts.append(Part("visor", P.translate(visor, (0, 0, 0.01)), visor_mat))
        parts.append(Part("button", P.translate(P.sphere(0.008, 10), (0, 0, h)), visor_mat))
    elif style == "flat":  # newsboy: low crown sloping forward, a short visor
        h = r * rng.uniform(0.5, 0.7)
        t = np.linspace(0.0, np.pi / 2, 10)
        profile = [(0.0, 0.0)] + [(r * 1.08 * np.cos(a) ** 0.4, h * np.sin(a)) for a in t]
        profile[-1] = (0.0, h)
        crown = P.scale(P.lathe(np.asarray(profile), segments=32), (1.15, 1.0, 1.0))
        v = crown.vertices.copy()
        v[:, 2] -= np.clip(v[:, 0], 0, None) / r * h * 0.35 * (v[:, 2] / h)
        v[:, 0] += (v[:, 2] / h) * r * 0.15
        crown = P._mesh(v, crown.faces)
        parts.append(Part("crown", crown, fabric))
        a = np.linspace(-np.pi / 2, np.pi / 2, 13)
        length = r * rng.uniform(0.35, 0.5)
        outline = np.vstack(
            [
                np.stack([length * np.cos(a), r * 0.85 * np.sin(a)], 1),
                [(-0.2 * r, r * 0.8), (-0.2 * r, -r * 0.8)],
            ]
        )
        visor = P.rotate(P.extrude(outline[::-1], 0.005), np.radians(15), "y")
        parts.append(Part("visor", P.translate(visor, (r * 1.1, 0, 0.01)), fabric))
    elif style == "beanie":
        if rng.uniform() < 0.5:  # ribbed knit
            fabric = draw_material(rng, "fabric", texture="stripes")
        cuff = r * rng.uniform(0.3, 0.6) if rng.uniform() < 0.65 else 0.0
        h = r * rng.uniform(1.0, 1.5)
        slouch = rng.uniform(1.0, 1.25)
        t = np.linspace(0.0, np.pi / 2, 14)
        profile = [(0.0, 0.0), (r, 0.0)] + [
            (r * (1 + (slouch - 1) * np.sin(2 * a)) * np.cos(a) ** 0.7, cuff * 0.5 + h * np.sin(a)) for a in t
        ]
        profile[-1] = (0.0, cuff * 0.5 + h)
        parts.append(Part("crown", P.lathe(np.asarray(profile), segments=32), fabric))
        if cuff > 0:
            band = P.cylinder(r * 1.06, cuff, 32, inner_radius=r * 0.9)
            knit = draw_material(rng, "fabric", texture=str(rng.choice(["solid", "stripes"])))
            parts.append(Part("cuff", P.translate(band, (0, 0, cuff / 2)), knit))
        if rng.uniform() < 0.5:
            pom = rng.uniform(0.025, 0.045)
            parts.append(
                Part(
                    "pompom",
                    P.translate(P.sphere(pom, 14), (0, 0, cuff * 0.5 + h + pom * 0.7)),
                    draw_material(rng, "fabric", texture="solid"),
                )
            )
    else:  # bucket
        h = r * rng.uniform(0.7, 1.0)
        top_r = r * rng.uniform(0.75, 0.95)
        brim_w = r * rng.uniform(0.4, 0.8)
        slope = brim_w * rng.uniform(0.2, 0.6)
        profile = [
            (0.0, h),
            (top_r - 0.01, h),
            (top_r, h - 0.01),
            (r, 0.0),
            (r + brim_w, -slope),
            (r + brim_w, -slope - 0.006),
            (r, -0.006),
            (0.0, -0.006),
        ]
        parts.append(Part("crown", P.lathe(np.asarray(profile), segments=32), fabric))
        if rng.uniform() < 0.6:
            band = P.cylinder(r * 1.0 + 0.002, h * 0.2, 32, inner_radius=r * 0.9)
            parts.append(
                Part(
                    "band", P.translate(band, (0, 0, h * 0.12)), draw_material(rng, "fabric", texture="solid")
                )
            )
    return parts
