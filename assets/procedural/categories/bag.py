"""Bag: a soft body (width along y, front at +x) with handles or straps.

Variation: style (handbag with a trapezoid body, a flap or none and two short arched handles or
one; tote with a tall open-topped body and two long straps; backpack with a rounded body, a
front pocket, a top grab loop and two shoulder straps on the back; duffel with a round body
along y and two handles over the top; messenger with a flap and a long shoulder strap);
width, height, depth and taper, handle height and thickness, pocket size, buckles, colours.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import draw_material

SIZE_RANGE = (0.25, 0.65)  # largest extent in metres, handles and straps included
SIZE_AXIS = "max"
SYMMETRY = Symmetry.none()


def _side_extrusion(outline, depth: float):
    """Extrude a (y, z) outline along x by ``depth``, centred on x = 0."""
    return P.rotate(P.rotate(P.extrude(np.asarray(outline), depth), np.pi / 2, "x"), np.pi / 2, "z")


def _arch(y0: float, y1: float, z: float, rise: float, x: float, section, count: int = 16):
    a = np.linspace(0.0, np.pi, count)
    c, half = (y0 + y1) / 2, (y1 - y0) / 2
    path = np.stack([np.full_like(a, x), c + half * np.cos(a), z + rise * np.sin(a)], 1)
    return P.sweep(path, section)


def build(rng: np.random.Generator) -> list[Part]:
    style = str(
        rng.choice(["handbag", "tote", "backpack", "duffel", "messenger"], p=[0.28, 0.18, 0.24, 0.15, 0.15])
    )
    shell = draw_material(rng, str(rng.choice(["fabric", "plastic", "wood"], p=[0.65, 0.2, 0.15])))
    if shell.roughness < 0.8 and rng.uniform() < 0.5:
        shell = draw_material(rng, "fabric")
    trim = draw_material(rng, str(rng.choice(["fabric", "rubber", "plastic"])))
    metal = draw_material(rng, "metal")
    parts = []
    strap_t = rng.uniform(0.006, 0.012)

    if style in ("handbag", "tote", "messenger"):
        W = {"handbag": (0.25, 0.38), "tote": (0.35, 0.45), "messenger": (0.32, 0.42)}[style]
        H = {"handbag": (0.18, 0.28), "tote": (0.32, 0.42), "messenger": (0.25, 0.32)}[style]
        W, H = rng.uniform(*W), rng.uniform(*H)
        D = rng.uniform(0.08, 0.16)
        taper = rng.uniform(0.7, 0.95) if style == "handbag" else rng.uniform(0.92, 1.08)
        r = rng.uniform(0.01, 0.05)
        outline = [
            (-W / 2 + r, 0.0),
            (W / 2 - r, 0.0),
            (W / 2, r),
            (W / 2 * taper, H),
            (-W / 2 * taper, H),
            (-W / 2, r),
        ]
        body = _side_extrusion(outline, D)
        v = body.vertices.copy()  # thinner at the top: soft bags pinch closed
        v[:, 0] *= 1.0 - 0.35 * (v[:, 2] / H) ** 2
        body = P._mesh(v, body.faces)
        parts.append(Part("body", body, shell))
        flap = style == "messenger" or (style == "handbag" and rng.uniform() < 0.5)
        if flap:
            fh = H * rng.uniform(0.4, 0.8)
            flap_w = W * taper * (1.0 if style == "messenger" else 1.02)
            fo = [(-flap_w / 2, H - fh), (flap_w / 2, H - fh), (flap_w / 2, H), (-flap_w / 2, H)]
            flap_mesh = P.translate(
                _side_extrusion(fo, 0.006), (D / 2 * (1 - 0.35 * ((H - fh / 2) / H) ** 2) + 0.004, 0, 0)
            )
            parts.append(Part("flap", flap_mesh, trim if rng.uniform() < 0.5 else shell))
            clasp = P.translate(
                P.box((0.01, 0.03, 0.02)),
                (D / 2 * (1 - 0.35 * ((H - fh) / H) ** 2) + 0.01, 0, H - fh + 0.015),
            )
            parts.append(Part("clasp", clasp, metal))
        section = (
            P.rounded_rectangle(strap_t * 2.5, strap_t, strap_t * 0.4, 2) if style != "handbag" else strap_t
        )
        handles = []
        if style == "messenger":  # one long strap from side to side over the top
            rise = rng.uniform(0.2, 0.32)
            handles.append(
                _arch(-W / 2 * taper - 0.005, W / 2 * taper + 0.005, H * 0.85, rise, 0.0, section, 24)
            )
        else:
            rise = rng.uniform(0.08, 0.14) if style == "handbag" else rng.uniform(0.18, 0.28)
            spread = W * taper * rng.uniform(0.25, 0.4)
            xs = (0.0,) if style == "handbag" and rng.uniform() < 0.35 else (D * 0.25, -D * 0.25)
            for x in xs:
                handles.append(_arch(-spread, spread, H - 0.01, rise, x * (1 - 0.35), section))
        parts.append(Part("handles", P.merge(handles), trim))
    elif style == "backpack":
        W, H, D = rng.uniform(0.26, 0.34), rng.uniform(0.38, 0.5), rng.uniform(0.12, 0.2)
        body = P.rounded_box((D, W, H), min(D, W) * rng.uniform(0.25, 0.45), 4)
        v = body.vertices.copy()
        v[:, 0] += np.clip(v[:, 0], 0, None) * 0.3 * np.sin(np.pi * (v[:, 2] / H + 0.5))  # bulging front
        body = P.translate(P._mesh(v, body.faces), (0, 0, H / 2))
        parts.append(Part("body", body, shell))
        ph, pw = H * rng.uniform(0.3, 0.5), W * rng.uniform(0.6, 0.85)
        pocket = P.translate(
            P.rounded_box((D * 0.35, pw, ph), min(D * 0.15, ph * 0.3), 3),
            (D / 2 + D * 0.05, 0, H * rng.uniform(0.2, 0.35) + ph / 2 * 0.5),
        )
        parts.append(Part("pocket", pocket, trim if rng.uniform() < 0.6 else shell))
        straps = []
        section = P.rounded_rectangle(0.05, strap_t * 1.5, strap_t * 0.6, 2)
        for s in (1, -1):
            y = s * W * rng.uniform(0.22, 0.3)
            t = np.linspace(0.0, 1.0, 12)
            bow = rng.uniform(0.03, 0.07)
            path = np.stack(
                [-D / 2 - 0.005 - bow * np.sin(np.pi * t), np.full_like(t, y), H * 0.92 - t * H * 0.8], 1
            )
            straps.append(P.sweep(path, section))
        straps.append(_arch(-0.04, 0.04, H - 0.01, 0.04, -D * 0.2, strap_t))
        parts.append(Part("straps", P.merge(straps), trim))
    else:  # duffel
        W, R = rng.uniform(0.45, 0.6), rng.uniform(0.12, 0.17)
        flat = rng.uniform(0.75, 1.0)
        body = P.rotate(P.scale(P.cylinder(R, W, 24), (1.0, flat, 1.0)), np.pi / 2, "x")
        body = P.rounded_box((2 * R, W, 2 * R * flat), R * flat * 0.95, 5) if rng.uniform() < 0.5 else body
        parts.append(Part("body", P.translate(body, (0, 0, R * flat)), shell))
        ends = [
            P.translate(
                P.rotate(P.cylinder(R * 0.9, 0.01, 24), np.pi / 2, "x"), (0, s * (W / 2 + 0.003), R * flat)
            )
            for s in (1, -1)
        ]
        parts.append(Part("end_panels", P.merge(ends), trim))
        spread = W * rng.uniform(0.15, 0.25)
        rise = rng.uniform(0.08, 0.14)
        handles = [
            _arch(
                -spread,
                spread,
                2 * R * flat - 0.01,
                rise,
                s * R * 0.3,
                P.rounded_rectangle(0.03, strap_t, strap_t * 0.4, 2),
            )
            for s in (1, -1)
        ]
        parts.append(Part("handles", P.merge(handles), trim))
    return parts
