"""Helmet: a domed shell, facing +x. Full-face motorcycle helmet (shell down to a chin bar, a
tinted visor across the eye port, maybe a spoiler), open-face helmet (shell cut at the brow,
maybe a clear visor), bicycle helmet (elongated vented shell with a peak), hard hat (dome, crown
ridge, brim) or military helmet (dome with a flared rim).

Variation: style, length-to-width-to-height proportions, how low the shell reaches, visor
size and tint, vent count, brim width, colours and two-tone paint.
"""

from __future__ import annotations

import numpy as np
import trimesh

from assets.procedural import primitives as P
from assets.procedural.asset import Part, Symmetry
from assets.procedural.materials import Material, draw_material

SIZE_RANGE = (0.22, 0.34)  # length (x) in metres
SIZE_AXIS = "x"
SYMMETRY = Symmetry.none()


def build(rng: np.random.Generator) -> list[Part]:
    style = str(
        rng.choice(
            ["fullface", "openface", "bicycle", "hardhat", "military"], p=[0.3, 0.15, 0.25, 0.15, 0.15]
        )
    )
    rx = rng.uniform(0.13, 0.15)
    ry = rx * rng.uniform(0.8, 0.9)
    rz = rx * rng.uniform(0.85, 1.0)
    paint = draw_material(rng, "car_paint" if style in ("fullface", "openface") else "plastic")
    if style == "fullface":
        shell = _patch((rx, ry, rz), (-np.pi, np.pi), (-1.05, np.pi / 2), 0.01, 28, 14)
        visor = _patch(
            (rx * 1.02, ry * 1.02, rz * 1.02), (-0.95, 0.95), (-0.05, rng.uniform(0.3, 0.5)), 0.004, 14, 5
        )
        parts = [Part("shell", shell, paint), Part("visor", visor, _tint(rng, dark=rng.uniform() < 0.7))]
        if rng.uniform() < 0.4:
            spoiler = P.translate(P.rounded_box((0.03, ry * 0.9, 0.015), 0.006, 2), (-rx * 0.95, 0, rz * 0.2))
            parts.append(Part("spoiler", spoiler, paint))
        vent = P.translate(P.box((0.03, ry * 0.5, 0.01)), (rx * 0.45, 0, rz * 0.9))
        low = -1.05
        neck = P.scale(
            P.torus(1.0, 0.012, major_segments=28, minor_segments=6),
            (rx * np.cos(low), ry * np.cos(low), 1.0),
        )
        chin = P.translate(
            P.scale(P.sphere(1.0, 12), (0.012, ry * 0.25, rz * 0.08)), (rx * 0.72, 0, -rz * 0.55)
        )
        dark = Material((0.1, 0.1, 0.1), roughness=0.6)
        parts.append(Part("vents", P.merge([vent, chin]), dark))
        parts.append(Part("neck_roll", P.translate(neck, (0, 0, rz * np.sin(low))), dark))
        return parts
    if style == "openface":
        dome = _patch((rx, ry, rz), (-np.pi, np.pi), (0.12, np.pi / 2), 0.01, 28, 9)
        skirt = _patch((rx, ry, rz), (0.9, 2 * np.pi - 0.9), (-0.85, 0.14), 0.01, 20, 6)
        parts = [Part("shell", P.merge([dome, skirt]), paint)]
        if rng.uniform() < 0.6:
            visor = _patch((rx * 1.04, ry * 1.04, rz * 1.04), (-1.1, 1.1), (-0.6, 0.25), 0.003, 16, 6)
            parts.append(Part("visor", visor, _tint(rng, dark=rng.uniform() < 0.3)))
        else:
            peak = P.translate(
                P.scale(P.cylinder(1.0, 0.006, 20), (rx * 0.35, ry * 0.7, 1.0)), (rx * 0.95, 0, rz * 0.12)
            )
            parts.append(Part("peak", peak, paint))
        return parts
    if style == "bicycle":
        rx *= rng.uniform(1.05, 1.2)
        shell = _patch((rx, ry, rz * 0.85), (-np.pi, np.pi), (0.0, np.pi / 2), 0.02, 28, 9)
        vents, n = [], int(rng.integers(3, 7))
        for y in np.linspace(-ry * 0.5, ry * 0.5, n):
            vent = P.rotate(P.scale(P.sphere(1.0, 12), (rx * 0.35, ry * 0.06, 0.012)), 0.0, "z")
            z = rz * 0.85 * np.sqrt(max(1 - (y / ry) ** 2, 0.0)) * 0.98
            vents.append(P.translate(vent, (0, y, z)))
        trim = Material((0.1, 0.1, 0.1), roughness=0.6)
        parts = [Part("shell", shell, paint), Part("vents", P.merge(vents), trim)]
        rim = P.scale(P.torus(1.0, 0.012, major_segments=28, minor_segments=6), (rx, ry, 1.0))
        parts.append(Part("rim", rim, trim if rng.uniform() < 0.6 else draw_material(rng, "plastic")))
        if rng.uniform() < 0.5:
            peak = P.translate(
                P.rotate(P.scale(P.cylinder(1.0, 0.005, 20), (rx * 0.25, ry * 0.6, 1.0)), -0.3, "y"),
                (rx * 0.98, 0, 0.02),
            )
            parts.append(Part("peak", peak, trim))
        return parts
    if style == "hardhat":
        dome = _patch((rx * 0.9, ry, rz), (-np.pi, np.pi), (0.0, np.pi / 2), 0.008, 28, 9)
        brim_w = rng.uniform(0.02, 0.05)
        brim = P.scale(P.cylinder(1.0, 0.008, 32), (rx * 0.9 + brim_w, ry + brim_w * 0.6, 1.0))
        if rng.uniform() < 0.6:  # a peak at the front instead of a full brim
            brim = P.merge(
                [
                    P.scale(P.cylinder(1.0, 0.008, 32), (rx * 0.9 + 0.008, ry + 0.008, 1.0)),
                    P.translate(
                        P.scale(P.cylinder(1.0, 0.008, 24), (rx * 0.5, ry * 0.75, 1.0)), (rx * 0.55, 0, 0)
                    ),
                ]
            )
        ridge = _patch((rx * 0.92, 0.015, rz * 1.04), (-np.pi / 2, np.pi / 2), (0.1, np.pi / 2), 0.01, 4, 10)
        ridge = (
            P.merge([P.rotate(ridge, -np.pi / 2, "z", about=(0, 0, 0)), ridge])
            if rng.uniform() < 0.3
            else ridge
        )
        yellow = Material(
            ((1.0, 0.8, 0.1), (0.95, 0.95, 0.95), (1.0, 0.45, 0.05), (0.1, 0.3, 0.8))[rng.integers(4)],
            roughness=0.4,
        )
        return [
            Part("shell", dome, yellow),
            Part("brim", P.translate(brim, (0, 0, 0.004)), yellow),
            Part("ridge", ridge, yellow),
        ]
    # military
    dome = _patch((rx * 0.95, ry, rz * 0.9), (-np.pi, np.pi), (0.05, np.pi / 2), 0.008, 28, 9)
    flare = rng.uniform(0.015, 0.035)
    rim = P.lathe(
        [(1.0, 0.012), (1.0 + flare / rx, -0.012), (1.0 + flare / rx, -0.018), (0.97, 0.008)], 32, closed=True
    )
    rim = P.scale(rim, (rx * 0.95, ry, 1.0))
    olive = Material(((0.3, 0.33, 0.2), (0.45, 0.4, 0.3), (0.25, 0.25, 0.25))[rng.integers(3)], roughness=0.9)
    return [Part("shell", dome, olive), Part("rim", P.translate(rim, (0, 0, 0.012)), olive)]


def _tint(rng, dark: bool) -> Material:
    if dark:
        return Material((0.05, 0.05, 0.07), roughness=0.05, metallic=0.3)
    return Material((0.6, 0.7, 0.75), roughness=0.05)


def _patch(radii, azimuth, elevation, thickness: float, nu: int, nv: int) -> trimesh.Trimesh:
    """A shell of an ellipsoid with ``radii`` between two azimuth angles (about z, 0 = +x) and two
    elevations (0 = equator), ``thickness`` thick inwards, closed along its edges."""
    u = np.linspace(*azimuth, nu + 1)
    v = np.linspace(*elevation, nv + 1)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    unit = np.stack([np.cos(vv) * np.cos(uu), np.cos(vv) * np.sin(uu), np.sin(vv)], -1)
    r = np.asarray(radii, dtype=np.float64)
    outer = unit * r
    inner = unit * np.maximum(r - thickness, r * 0.5)
    rows, cols = uu.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    quads = np.stack([a, b, c, d], -1).reshape(-1, 4)
    sheet = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    n = rows * cols
    faces = [sheet, sheet[:, ::-1] + n]
    # Edge strips join the outer and the inner sheet around the patch boundary.
    border = np.concatenate([idx[:, 0], idx[-1, 1:], idx[::-1, -1][1:], idx[0, ::-1][1:]])
    nxt = np.roll(border, -1)
    faces.append(np.stack([border, nxt, nxt + n], 1))
    faces.append(np.stack([border, nxt + n, border + n], 1))
    vertices = np.concatenate([outer.reshape(-1, 3), inner.reshape(-1, 3)])
    faces = np.concatenate(faces)
    # Orient: the outer sheet's normals point away from the centre.
    tri = vertices[sheet]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    if np.einsum("ij,ij->", normal, tri.mean(1)) < 0:
        faces = faces[:, ::-1]
    return trimesh.Trimesh(vertices, faces, process=False)
