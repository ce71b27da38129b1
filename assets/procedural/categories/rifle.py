"""Rifle: a long barrel along +x (the muzzle end), a receiver, a stock at the back and a grip and
trigger guard underneath.

Variation: style (wooden bolt-action hunting rifle with a scope and a bolt handle; modern
rifle with a pistol grip, a box or curved magazine, a handguard, a carry handle or a rail
sight, a muzzle brake; lever-action carbine with a tube magazine under the barrel), barrel
length and thickness, stock drop and shape, magazine size and curve, optional bipod and sling.
"""

from __future__ import annotations

import numpy as np

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.8, 1.3)  # length in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()

_BLACK = Material((0.08, 0.08, 0.08), roughness=0.6, metallic=0.3)
_STEEL = Material((0.22, 0.22, 0.24), roughness=0.35, metallic=0.9)


def _side(profile, width: float):
    """Extrude an (x, z) profile across y."""
    return P.rotate(P.extrude(np.asarray(profile, dtype=np.float64), width), np.pi / 2, "x")


def _along_x(mesh):
    return P.rotate(mesh, np.pi / 2, "y")


def build(rng: np.random.Generator) -> list[Part]:
    style = str(rng.choice(["hunting", "modern", "lever"], p=[0.4, 0.4, 0.2]))
    barrel_l = rng.uniform(0.45, 0.65) if style != "lever" else rng.uniform(0.4, 0.5)
    barrel_r = rng.uniform(0.009, 0.014)
    rec_l = rng.uniform(0.18, 0.26)
    rec_h = rng.uniform(0.045, 0.07) if style != "modern" else rng.uniform(0.06, 0.08)
    rec_w = rng.uniform(0.028, 0.04)
    wood = draw_material(rng, "wood")
    furniture = _BLACK if style == "modern" else wood
    if style == "modern" and rng.uniform() < 0.3:
        furniture = Material(((0.55, 0.48, 0.35), (0.3, 0.33, 0.22))[rng.integers(2)], roughness=0.8)
    parts = []
    # Receiver from x = 0 to rec_l, bore axis at z = 0.
    receiver = P.translate(P.rounded_box((rec_l, rec_w, rec_h), 0.006, 2), (rec_l / 2, 0, -rec_h * 0.2))
    barrel = P.translate(_along_x(P.cylinder(barrel_r, barrel_l, 14)), (rec_l + barrel_l / 2, 0, 0))
    metal = [receiver, barrel]
    drop = rng.uniform(0.02, 0.07)
    stock_l = rng.uniform(0.3, 0.38)
    butt_h = rng.uniform(0.11, 0.15)
    if style == "modern":
        # Buttstock: a straight tube and a stepped butt, a pistol grip, a magazine.
        stock = _side(
            [
                (0, rec_h * 0.3),
                (-stock_l, rec_h * 0.3),
                (-stock_l, rec_h * 0.3 - butt_h),
                (-stock_l * 0.45, -rec_h * 0.7),
                (0, -rec_h * 0.5),
            ],
            rec_w * 0.9,
        )
        grip = _side(
            [
                (rec_l * 0.25, -rec_h * 0.65),
                (rec_l * 0.05, -rec_h * 0.65),
                (-0.02, -rec_h * 0.65 - 0.1),
                (0.015, -rec_h * 0.65 - 0.11),
            ],
            rec_w * 0.9,
        )
        guard_l = barrel_l * rng.uniform(0.45, 0.7)
        guard_r = barrel_r * rng.uniform(2.2, 3.0)
        handguard = P.translate(
            _along_x(P.cylinder(guard_r, guard_l, 10 if rng.uniform() < 0.5 else 16)),
            (rec_l + guard_l / 2, 0, -barrel_r * 0.5),
        )
        mag_l, mag_h = rng.uniform(0.05, 0.07), rng.uniform(0.1, 0.22)
        curve = rng.uniform(0.0, 0.5)
        t = np.linspace(0.0, 1.0, 8)
        front = np.stack([rec_l * 0.75 + curve * mag_h * t**2 * 0.5, -rec_h * 0.7 - mag_h * t], 1)
        back = front[::-1] - [mag_l, 0]
        magazine = _side(np.vstack([front, back]), rec_w * 0.75)
        parts += [
            Part("stock", stock, furniture),
            Part("grip", grip, furniture),
            Part("handguard", handguard, furniture),
            Part("magazine", magazine, _BLACK),
        ]
        if rng.uniform() < 0.4:  # carry handle
            handle = _side(
                [
                    (rec_l * 0.1, rec_h * 0.3),
                    (rec_l * 0.9, rec_h * 0.3),
                    (rec_l * 0.85, rec_h * 0.3 + 0.05),
                    (rec_l * 0.15, rec_h * 0.3 + 0.05),
                ],
                rec_w * 0.5,
            )
            metal.append(handle)
        else:  # rail and a small optic
            metal.append(
                P.translate(P.box((rec_l * 1.1, rec_w * 0.6, 0.012)), (rec_l * 0.5, 0, rec_h * 0.35))
            )
            if rng.uniform() < 0.6:
                metal.append(
                    P.translate(_along_x(P.cylinder(0.018, 0.09, 14)), (rec_l * 0.5, 0, rec_h * 0.35 + 0.03))
                )
        brake = P.translate(_along_x(P.cylinder(barrel_r * 1.6, 0.05, 10)), (rec_l + barrel_l, 0, 0))
        metal.append(brake)
        sight = P.translate(P.box((0.015, 0.01, 0.05)), (rec_l + guard_l + 0.03, 0, 0.025))
        metal.append(sight)
    else:
        # One-piece wooden stock: butt, wrist, forend under the barrel.
        fore_l = barrel_l * (rng.uniform(0.45, 0.7) if style == "hunting" else rng.uniform(0.3, 0.45))
        comb = rec_h * 0.2
        stock = _side(
            [
                (rec_l + fore_l, -barrel_r * 0.3),
                (rec_l + fore_l, -barrel_r * 2.6),
                (rec_l * 0.6, -rec_h * 0.9),
                (rec_l * 0.1, -rec_h * 0.9),
                (-0.05, -rec_h - drop * 0.5),
                (-stock_l, -butt_h - drop),
                (-stock_l - 0.01, -drop * 0.6),
                (-stock_l * 0.25, comb - drop * 0.3),
                (0, comb * 0.3),
            ],
            rec_w * 1.1,
        )
        parts.append(Part("stock", stock, wood))
        if style == "hunting":
            if rng.uniform() < 0.75:  # scope with bells and two rings
                sl = rng.uniform(0.25, 0.36)
                sr = rng.uniform(0.012, 0.016)
                prof = [
                    (0, -sl / 2),
                    (sr * 2.0, -sl / 2),
                    (sr * 1.9, -sl / 2 + 0.05),
                    (sr, -sl / 4),
                    (sr, sl / 4),
                    (sr * 1.4, sl / 2 - 0.07),
                    (sr * 1.6, sl / 2),
                    (0, sl / 2),
                ]
                scope = P.translate(_along_x(P.lathe(prof, 18)), (rec_l * 0.5, 0, rec_h * 0.3 + sr * 2.4))
                rings = [
                    P.translate(
                        P.box((0.012, rec_w * 0.8, sr * 2.4)),
                        (rec_l * 0.5 + s * sl * 0.2, 0, rec_h * 0.3 + sr * 1.0),
                    )
                    for s in (1, -1)
                ]
                parts.append(Part("scope", P.merge([scope, *rings]), _BLACK))
            bolt = P.merge(
                [
                    P.rod((rec_l * 0.3, 0, 0), (rec_l * 0.3, -0.05, -0.02), 0.005, 8),
                    P.translate(P.sphere(0.01, 10), (rec_l * 0.3, -0.05, -0.02)),
                ]
            )
            metal.append(bolt)
        else:  # lever action: tube magazine and a lever loop
            metal.append(
                P.translate(
                    _along_x(P.cylinder(barrel_r * 0.8, barrel_l * 0.85, 12)),
                    (rec_l + barrel_l * 0.85 / 2, 0, -barrel_r * 2.0),
                )
            )
            loop = P.torus(0.03, 0.004, arc=np.pi * 1.3, major_segments=16, minor_segments=6)
            loop = P.rotate(P.rotate(loop, np.pi / 2, "x"), np.pi * 0.85, "y")
            metal.append(P.translate(loop, (rec_l * 0.35, 0, -rec_h * 0.9 - 0.02)))
    # Trigger guard: a half ring under the receiver.
    guard = P.rotate(P.torus(0.022, 0.004, arc=np.pi, major_segments=14, minor_segments=6), np.pi / 2, "x")
    guard = P.rotate(guard, np.pi, "x")
    metal.append(P.translate(guard, (rec_l * 0.35 if style != "modern" else rec_l * 0.4, 0, -rec_h * 0.68)))
    metal.append(P.translate(P.box((0.006, 0.005, 0.025)), (rec_l * 0.38, 0, -rec_h * 0.75)))
    parts.insert(0, Part("action", P.merge(metal), _STEEL if style != "modern" else _BLACK))
    if rng.uniform() < 0.25:  # bipod folded down under the forend
        x = rec_l + barrel_l * 0.45
        legs = [P.rod((x, 0, -barrel_r * 2), (x + 0.04, s * 0.06, -0.2), 0.005, 8) for s in (1, -1)]
        parts.append(Part("bipod", P.merge(legs), _BLACK))
    elif rng.uniform() < 0.35:  # sling from the forend to the butt
        a, b = np.array([rec_l + barrel_l * 0.4, -0.02]), np.array([-stock_l * 0.8, -butt_h * 0.9])
        t = np.linspace(0.0, 1.0, 14)
        pts = a + (b - a) * t[:, None]
        sag = 0.08 * np.sin(np.pi * t)
        path = np.stack([pts[:, 0], np.full_like(t, -rec_w * 0.6), pts[:, 1] - sag], 1)
        parts.append(
            Part(
                "sling",
                P.sweep(
                    path, np.array([(-0.0015, -0.012), (0.0015, -0.012), (0.0015, 0.012), (-0.0015, 0.012)])
                ),
                draw_material(rng, "fabric"),
            )
        )
    return parts
