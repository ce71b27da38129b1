"""Telephone: a desk phone (sloped base, keypad, handset in its cradle, coiled cord), a rotary
phone (domed body, dial, handset on a forked cradle) or a mobile phone (a slab with a screen,
or a feature phone with a screen over a keypad), lying face up with the top end at +x.

Variation: style; base slope, width and depth; keypad rows and columns, key size; display or
none; handset length and grip thickness; cord turns; phone slab aspect, corner radius,
thickness, camera bump; colours.
"""

from __future__ import annotations

import numpy as np
import trimesh

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.12, 0.26)  # largest extent in metres
SIZE_AXIS = "max"
SYMMETRY = Symmetry.none()

_GLASS = Material((0.04, 0.05, 0.08), roughness=0.05, metallic=0.1)


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["desk", "rotary", "mobile", "feature"], p=[0.35, 0.2, 0.3, 0.15]))
    return {"desk": _desk, "rotary": _rotary, "mobile": _mobile, "feature": _feature}[style](rng)


def _keypad(rows: int, cols: int, pitch: float, key: trimesh.Trimesh) -> trimesh.Trimesh:
    """A grid of keys in the xy plane centred on the origin (row 0 at +x)."""
    gx, gy = np.meshgrid(
        (np.arange(rows) - (rows - 1) / 2) * -pitch, (np.arange(cols) - (cols - 1) / 2) * pitch, indexing="ij"
    )
    return P.tile(key, np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], 1))


def _handset(rng, length: float, grip: float) -> trimesh.Trimesh:
    """Handset lying along y: a bowed grip with an ear cup and a mouth cup facing -z."""
    t = np.linspace(-1.0, 1.0, 12)
    bow = grip * rng.uniform(0.8, 1.6)
    path = np.stack([np.zeros_like(t), t * length / 2, bow * (1 - t**2)], 1)
    section = P.rounded_rectangle(grip * 1.4, grip, grip * 0.4, 3)
    handle = P.sweep(path, section)
    cup_r = grip * rng.uniform(1.1, 1.5)
    cups = [
        P.translate(P.frustum(cup_r, cup_r * 0.8, grip * 1.2, 16), (0, s * length / 2, 0)) for s in (1, -1)
    ]
    return P.merge([handle, *cups])


def _desk(rng) -> list[Part]:
    d = rng.uniform(0.17, 0.23)
    w = d * rng.uniform(0.9, 1.25)
    h_front, h_back = rng.uniform(0.02, 0.04), rng.uniform(0.06, 0.1)
    pts = []
    for x, h in ((d / 2, h_front), (-d / 2, h_back)):
        for y in (w / 2, -w / 2):
            pts += [(x, y, 0.0), (x * 0.97, y * 0.97, h)]
    body = P.convex_hull(np.array(pts))
    slope = np.arctan2(h_back - h_front, d)
    plastic = draw_material(rng, "plastic")
    rows, cols = 4, 3
    pitch = d * rng.uniform(0.12, 0.15)
    key = P.rounded_box((pitch * 0.75, pitch * 0.85, 0.005), pitch * 0.15, 1)
    pad_y = -w * rng.uniform(0.05, 0.2)
    pad_x = d * rng.uniform(0.05, 0.15)
    z_at = h_front + (d / 2 - pad_x) * np.tan(slope)
    keys = P.rotate(_keypad(rows, cols, pitch, key), slope, "y")
    keys = P.translate(keys, (pad_x, pad_y, z_at + 0.002))
    key_color = Material(tuple(float(c) for c in np.full(3, rng.choice([0.12, 0.85]))), roughness=0.4)
    parts = [Part("base", body, plastic), Part("keys", keys, key_color)]
    if rng.uniform() < 0.5:
        disp = P.rotate(P.box((pitch * 1.2, pitch * 3.2, 0.003)), slope, "y")
        xd = pad_x - pitch * 2.8
        parts.append(
            Part(
                "display",
                P.translate(disp, (xd, pad_y, h_front + (d / 2 - xd) * np.tan(slope))),
                Material((0.45, 0.55, 0.45), roughness=0.2),
            )
        )
    # Handset along the left (+y) side, resting on the top of the base, along x.
    hl = d * rng.uniform(0.9, 1.05)
    grip = hl * rng.uniform(0.09, 0.12)
    hs = P.rotate(_handset(rng, hl, grip), np.pi / 2, "z")  # along y -> along x
    hs = P.rotate(hs, slope, "y")
    y_hs = w / 2 - grip * 1.6
    hs = P.translate(hs, (0, y_hs, (h_front + h_back) / 2 + grip * 0.6))
    shade = rng.uniform(0.55, 0.8)  # the handset is a darker shade of the body, or black
    hs_color = tuple(c * shade for c in plastic.color) if rng.uniform() < 0.6 else (0.08, 0.08, 0.08)
    handset_material = Material(hs_color, roughness=plastic.roughness)
    parts.append(Part("handset", hs, handset_material))
    # A coiled cord from the handset's mouth end to the side of the base.
    turns = int(rng.integers(8, 16))
    s = np.linspace(0.0, 1.0, turns * 8)
    start = np.array([d / 2 * 0.9, w / 2, h_front])
    end = np.array([-d * 0.2, w / 2 + grip * 2.5, 0.006])
    axis = start + (end - start) * s[:, None]
    a = 2 * np.pi * turns * s
    coil_r = grip * 0.45
    path = axis + coil_r * np.stack([np.cos(a) * 0.0 + np.sin(a) * 0.7, np.cos(a), np.sin(a) * 0.7], 1)
    parts.append(Part("cord", P.sweep(path, coil_r * 0.3, 6), handset_material))
    return parts


def _rotary(rng) -> list[Part]:
    d = rng.uniform(0.18, 0.23)
    w = d * rng.uniform(0.85, 1.05)
    h = d * rng.uniform(0.45, 0.6)
    top_l, top_x = d * rng.uniform(0.45, 0.6), -d * rng.uniform(0.1, 0.2)  # top face, set back
    top_h = h * 0.8
    body = P.convex_hull(
        np.concatenate(
            [
                np.column_stack([P.rounded_rectangle(d, w, d * 0.15, 3), np.zeros(16)]),
                np.column_stack(
                    [P.rounded_rectangle(top_l, w * 0.7, d * 0.12, 3) + [top_x, 0.0], np.full(16, top_h)]
                ),
            ]
        )
    )
    color = draw_material(rng, "ceramic")
    # The dial sits on the sloped front face, from (d/2, 0) up to the top face's front edge.
    run, rise = d / 2 - (top_x + top_l / 2), top_h
    slope = float(np.arctan2(run, rise))  # the face normal's tilt from vertical
    dial_r = min(np.hypot(run, rise) * 0.42, w * 0.36)
    dial = P.cylinder(dial_r, 0.008, 32)
    holes = [
        P.translate(
            P.cylinder(dial_r * 0.13, 0.009, 10), (dial_r * 0.7 * np.cos(a), dial_r * 0.7 * np.sin(a), 0.001)
        )
        for a in np.radians(np.linspace(-60, 240, 10))
    ]
    centre = P.translate(P.cylinder(dial_r * 0.4, 0.01, 24), (0, 0, 0.002))
    place = (d / 2 - run * 0.5 + 0.004 * np.cos(slope), 0, rise * 0.5 + 0.004 * np.sin(slope))

    def on_front(mesh):
        return P.translate(P.rotate(mesh, np.pi / 2 - slope, "y"), place)

    parts = [
        Part("body", body, color),
        Part("dial", on_front(dial), Material((0.85, 0.85, 0.86), roughness=0.2, metallic=0.8)),
        Part("dial_holes", on_front(P.merge(holes + [centre])), Material((0.1, 0.1, 0.1), roughness=0.5)),
    ]
    h = top_h
    hl = d * rng.uniform(1.0, 1.2)
    grip = hl * rng.uniform(0.08, 0.1)
    cradle = [
        P.rod((top_x, s * hl * 0.4, h * 0.8), (top_x, s * hl * 0.4, h + grip * 0.6), grip * 0.4, 8)
        for s in (1, -1)
    ]
    parts.append(Part("cradle", P.merge(cradle), color))
    parts.append(Part("handset", P.translate(_handset(rng, hl, grip), (top_x, 0, h + grip * 1.1)), color))
    return parts


def _mobile(rng) -> list[Part]:
    length = rng.uniform(0.13, 0.17)
    width = length * rng.uniform(0.45, 0.52)
    t = rng.uniform(0.007, 0.011)
    corner = width * rng.uniform(0.08, 0.2)
    body = P.translate(P.extrude(P.rounded_rectangle(length, width, corner, 4), t), (0, 0, t / 2))
    bezel = width * rng.uniform(0.02, 0.07)
    screen = P.extrude(
        P.rounded_rectangle(length - 2 * bezel, width - 2 * bezel, max(corner - bezel, 0.001), 4), 0.0008
    )
    frame = Material(
        tuple(
            float(c)
            for c in rng.choice([[0.1, 0.1, 0.1], [0.8, 0.8, 0.82], [0.85, 0.75, 0.6], [0.2, 0.3, 0.45]])
        ),
        roughness=0.3,
        metallic=0.7,
    )
    parts = [Part("body", body, frame), Part("screen", P.translate(screen, (0, 0, t + 0.0003)), _GLASS)]
    # Camera bump on the back (-z), near the top end (+x).
    bump_w = width * rng.uniform(0.25, 0.45)
    bump = P.rounded_box((bump_w, bump_w * rng.uniform(0.6, 1.0), 0.0015), bump_w * 0.2, 2)
    lenses = [
        P.translate(P.cylinder(bump_w * 0.16, 0.002, 16), (s * bump_w * 0.22, 0, -0.001)) for s in (1, -1)
    ]
    y_cam = width / 2 - bump_w * 0.7
    back = P.translate(P.merge([bump, *lenses]), (length / 2 - bump_w * 0.7, y_cam, -0.0006))
    parts.append(Part("camera", back, _GLASS))
    speaker = P.translate(
        P.box((0.0012, width * 0.2, 0.0008)), (length / 2 - bezel * 0.5 - 0.002, 0, t + 0.0008)
    )
    parts.append(Part("earpiece", speaker, Material((0.2, 0.2, 0.2), roughness=0.6)))
    return parts


def _feature(rng) -> list[Part]:
    length = rng.uniform(0.1, 0.13)
    width = length * rng.uniform(0.38, 0.46)
    t = rng.uniform(0.012, 0.018)
    body = P.translate(P.rounded_box((length, width, t), min(t * 0.45, width * 0.2), 3), (0, 0, t / 2))
    shell = draw_material(rng, "plastic")
    scr_l = length * rng.uniform(0.28, 0.36)
    screen = P.translate(
        P.box((scr_l, width * 0.75, 0.001)), (length / 2 - length * 0.1 - scr_l / 2, 0, t + 0.0003)
    )
    pitch = width * 0.25
    keys = _keypad(5, 3, length * 0.09, P.rounded_box((pitch * 0.7, pitch * 0.85, 0.0025), pitch * 0.2, 1))
    keys = P.translate(keys, (-length * 0.18, 0, t))
    nav = P.translate(
        P.cylinder(width * 0.15, 0.002, 16), (length / 2 - length * 0.1 - scr_l - length * 0.07, 0, t)
    )
    return [
        Part("body", body, shell),
        Part("screen", screen, _GLASS),
        Part(
            "keys",
            P.merge([keys, nav]),
            draw_material(rng, "plastic")
            if rng.uniform() < 0.5
            else Material((0.75, 0.75, 0.78), roughness=0.4, metallic=0.5),
        ),
    ]
