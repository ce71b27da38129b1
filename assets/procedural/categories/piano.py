"""Piano: an upright (tall cabinet, keyboard shelf, fallboard, music desk, toe blocks) or a
grand (curved case on three legs, lid propped open on a stick, keyboard at the front, pedal
lyre). The pianist sits at +x, facing -x.

Variation: style, cabinet height and depth, keyboard width (61-88 keys), case length and
bentside curve, lid opening angle and prop height, leg shape, cabinet finish (black lacquer,
white, wood).
"""

from __future__ import annotations

import numpy as np
import trimesh

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (1.2, 2.6)  # largest extent in metres (upright width, grand length)
SIZE_AXIS = "max"
SYMMETRY = Symmetry.none()

_WHITE_KEY = Material((0.95, 0.94, 0.9), roughness=0.3)
_BLACK_KEY = Material((0.04, 0.04, 0.04), roughness=0.3)


def _finish(rng) -> Material:
    kind = rng.choice(["black", "white", "wood"], p=[0.55, 0.15, 0.3])
    if kind == "wood":
        return draw_material(rng, "wood")
    value = 0.04 if kind == "black" else 0.92
    return Material((value, value, value), roughness=0.1, metallic=0.1)


def _side(profile, width: float):
    return P.rotate(P.extrude(np.asarray(profile, dtype=np.float64), width), np.pi / 2, "x")


def _keys(
    rng, x_front: float, z: float, width: float, depth: float
) -> tuple[trimesh.Trimesh, trimesh.Trimesh]:
    """White keys spanning ``width`` along y with their front edge at ``x_front``; black keys
    in the 2-3 pattern."""
    whites = int(rng.choice([36, 45, 52]))  # 61, 76 and 88 keys
    pitch = width / whites
    y = -width / 2 + pitch * (np.arange(whites) + 0.5)
    white = P.box((depth, pitch * 0.92, 0.02))
    w = P.tile(white, np.stack([np.full(whites, x_front - depth / 2), y, np.full(whites, z + 0.01)], 1))
    pattern = np.array([1, 1, 0, 1, 1, 1, 0])  # a black key after C, D, F, G, A
    start = 5 if whites == 52 else 0  # an 88-key keyboard starts on A
    has = pattern[(np.arange(whites - 1) + start) % 7].astype(bool)
    yb = (y[:-1] + pitch / 2)[has]
    black = P.box((depth * 0.6, pitch * 0.55, 0.02))
    b = P.tile(black, np.stack([np.full(len(yb), x_front - depth * 0.7), yb, np.full(len(yb), z + 0.025)], 1))
    return w, b


def build(rng: np.random.Generator) -> list[Part]:
    return _grand(rng) if rng.uniform() < 0.45 else _upright(rng)


def _upright(rng) -> list[Part]:
    width = rng.uniform(1.4, 1.55)
    height = rng.uniform(1.0, 1.35)
    depth = rng.uniform(0.5, 0.65)
    case = _finish(rng)
    kb_z = 0.72
    kb_depth = 0.15
    cabinet_d = depth - kb_depth - 0.03
    body = [P.translate(P.box((cabinet_d, width, height)), (-depth / 2 + cabinet_d / 2, 0, height / 2))]
    x_face = -depth / 2 + cabinet_d
    # Keybed: a shelf under the keys; key slip and cheeks on both ends.
    body.append(P.translate(P.box((kb_depth + 0.03, width, 0.06)), (x_face + kb_depth / 2, 0, kb_z - 0.03)))
    cheek_w = 0.05
    for s in (1, -1):
        body.append(
            P.translate(
                P.box((kb_depth + 0.04, cheek_w, 0.1)),
                (x_face + kb_depth / 2 + 0.005, s * (width / 2 - cheek_w / 2), kb_z + 0.02),
            )
        )
    # Fallboard (open, leaning against the cabinet) and a music desk ledge.
    body.append(
        P.translate(
            P.rotate(P.box((0.02, width - 2 * cheek_w, 0.12)), -0.2, "y"), (x_face + 0.01, 0, kb_z + 0.12)
        )
    )
    body.append(P.translate(P.box((0.05, width * 0.7, 0.02)), (x_face + 0.02, 0, kb_z + 0.25)))
    if rng.uniform() < 0.5:  # a top lid that overhangs a little
        body.append(
            P.translate(
                P.box((cabinet_d + 0.04, width + 0.03, 0.025)), (-depth / 2 + cabinet_d / 2, 0, height)
            )
        )
    # Legs / toe blocks under the keybed.
    toes = [
        P.translate(
            P.box((kb_depth + 0.05, 0.06, kb_z - 0.06)),
            (x_face + kb_depth / 2, s * (width / 2 - 0.05), (kb_z - 0.06) / 2),
        )
        for s in (1, -1)
    ]
    whites, blacks = _keys(rng, x_face + kb_depth, kb_z, width - 2 * cheek_w - 0.01, kb_depth)
    pedals = [
        P.translate(P.box((0.08, 0.025, 0.012)), (x_face + 0.04, y, 0.07))
        for y in (-0.08, 0.0, 0.08)[: int(rng.integers(2, 4))]
    ]
    return [
        Part("cabinet", P.merge(body + toes), case),
        Part("white_keys", whites, _WHITE_KEY),
        Part("black_keys", blacks, _BLACK_KEY),
        Part("pedals", P.merge(pedals), Material((0.83, 0.69, 0.22), roughness=0.2, metallic=1.0)),
    ]


def _grand(rng) -> list[Part]:
    length = rng.uniform(1.5, 2.6)
    width = rng.uniform(1.45, 1.55)
    case_h = rng.uniform(0.28, 0.35)
    z0 = rng.uniform(0.58, 0.65)  # bottom of the case
    case = _finish(rng)
    # Outline in (x, y): keyboard end at x = 0 (front), tail at x = -length; straight side at
    # y = -width/2, bentside curving in on the +y side.
    kb_depth = 0.16
    t = np.linspace(0.0, 1.0, 16)
    tail_w = width * rng.uniform(0.2, 0.3)
    waist = rng.uniform(0.35, 0.55)
    xb = -kb_depth - t * (length - kb_depth)
    yb = -width / 2 + tail_w + (width - tail_w) * (1 - t) ** 0.8 * (1 - waist * np.sin(np.pi * t) ** 2) ** 0.5
    curve = np.stack([xb, yb], 1)
    tail_end = [(-length, -width / 2 + tail_w * 0.6), (-length + tail_w * 0.3, -width / 2)]
    outline = np.vstack([[(-kb_depth, -width / 2), (-kb_depth, width / 2)], curve[1:], tail_end])
    body = P.translate(P.extrude(outline, case_h), (0, 0, z0 + case_h / 2))
    # The keyboard stands in front of the case between two cheeks, on a key slip.
    key_z = z0 + case_h * 0.35
    slip = P.translate(
        P.box((kb_depth + 0.04, width, key_z - z0)), (-kb_depth / 2 + 0.02, 0, (z0 + key_z) / 2)
    )
    cheeks = [
        P.translate(
            P.box((kb_depth + 0.04, 0.05, case_h * 0.75)),
            (-kb_depth / 2 + 0.02, s * (width / 2 - 0.025), z0 + case_h * 0.375),
        )
        for s in (1, -1)
    ]
    whites, blacks = _keys(rng, 0.03, key_z, width - 0.12, kb_depth)
    # Lid: the case outline behind the music desk, hinged on the straight side (-y), propped open.
    lid_outline = np.vstack(
        [[(-kb_depth - 0.1, -width / 2), (-kb_depth - 0.1, width / 2)], curve[1:], tail_end]
    )
    lid = P.translate(P.extrude(lid_outline, 0.02), (0, width / 2, 0))  # hinge line on y = 0
    angle = np.radians(rng.uniform(20.0, 45.0)) if rng.uniform() < 0.8 else 0.0
    lid = P.rotate(lid, angle, "x")  # the +y edge rises
    lid = P.translate(lid, (0, -width / 2, z0 + case_h + 0.01))
    parts = [
        Part("case", P.merge([body, slip, *cheeks]), case),
        Part("lid", lid, case),
        Part("white_keys", whites, _WHITE_KEY),
        Part("black_keys", blacks, _BLACK_KEY),
    ]
    if angle > 0.0:
        y_prop = width * 0.35
        z_top = z0 + case_h + np.sin(angle) * (y_prop + width / 2)
        parts.append(
            Part(
                "prop",
                P.rod((-length * 0.45, y_prop, z0 + case_h), (-length * 0.45, y_prop, z_top), 0.012, 8),
                case,
            )
        )
    # Three legs: two at the front corners, one at the tail; a pedal lyre in front.
    leg_r = rng.uniform(0.04, 0.07)
    tapered = rng.uniform() < 0.6
    legs = []
    for x, y in (
        (-0.1, width / 2 - 0.12),
        (-0.1, -width / 2 + 0.12),
        (-length * 0.8, -width / 2 + tail_w * 0.6),
    ):
        leg = (
            P.frustum(leg_r * (0.6 if tapered else 1.0), leg_r, z0, 12)
            if rng.uniform() < 0.7
            else P.box((2 * leg_r, 2 * leg_r, z0))
        )
        legs.append(P.translate(leg, (x, y, z0 / 2)))
    lyre = [
        P.translate(P.box((0.08, 0.2, 0.05)), (-kb_depth - 0.15, 0, 0.06)),
        P.translate(P.box((0.04, 0.04, z0 - 0.1)), (-kb_depth - 0.15, 0, z0 / 2 + 0.02)),
    ]
    parts.append(Part("legs", P.merge(legs + lyre), case))
    pedals = [
        P.translate(P.box((0.1, 0.025, 0.012)), (-kb_depth - 0.08, y, 0.06)) for y in (-0.05, 0.0, 0.05)
    ]
    parts.append(Part("pedals", P.merge(pedals), Material((0.83, 0.69, 0.22), roughness=0.2, metallic=1.0)))
    return parts
