"""Letters: URDF objects built hierarchically, cubes into bars and bars into a letter shape.

Each of the ten shapes is a category. An instance draws its width and height in cubes and its cube
size; every cube independently draws its density (so its mass) and its lateral friction, which the
URDF carries per link (``<inertial><mass>`` and pybullet's ``<contact><lateral_friction>``). With
``homogeneous=True`` the same geometry gets one density and one friction for every cube, the data
a conventional DexNet is trained on. The object's frame: x right and y up in the letter's plane,
z up out of the table, origin at the centre of the letter's bounding box, bottom face at z = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Cell = tuple[int, int]

CATEGORIES = ("I", "L", "T", "U", "H", "E", "F", "O", "S", "plus")
WIDTH_CUBES = (3, 5)  # inclusive range of the letter's width in cubes
HEIGHT_CUBES = (5, 7)
CUBE_SIZE = (0.02, 0.03)  # metres, one size per instance
DENSITY = (200.0, 4000.0)  # kg/m^3, log-uniform per cube (balsa to heavy metal-filled plastic)
FRICTION = (0.2, 1.0)  # lateral friction per cube (pybullet multiplies it with the finger's)
HOMOGENEOUS_DENSITY = math.sqrt(DENSITY[0] * DENSITY[1])  # geometric mean, ~894 kg/m^3
HOMOGENEOUS_FRICTION = 0.6


def _row(y: int, x0: int, x1: int) -> list[Cell]:
    return [(x, y) for x in range(x0, x1 + 1)]


def _col(x: int, y0: int, y1: int) -> list[Cell]:
    return [(x, y) for y in range(y0, y1 + 1)]


def bars(category: str, w: int, h: int) -> list[list[Cell]]:
    """The bars of a letter ``w`` cubes wide and ``h`` high, as disjoint lists of grid cells."""
    m, c = h // 2, w // 2
    shapes = {
        "I": lambda: [_col(0, 0, h - 1)],
        "L": lambda: [_col(0, 0, h - 1), _row(0, 1, w - 1)],
        "T": lambda: [_row(h - 1, 0, w - 1), _col(c, 0, h - 2)],
        "U": lambda: [_col(0, 0, h - 1), _row(0, 1, w - 2), _col(w - 1, 0, h - 1)],
        "H": lambda: [_col(0, 0, h - 1), _row(m, 1, w - 2), _col(w - 1, 0, h - 1)],
        "E": lambda: [_col(0, 0, h - 1), _row(0, 1, w - 1), _row(m, 1, w - 1), _row(h - 1, 1, w - 1)],
        "F": lambda: [_col(0, 0, h - 1), _row(m, 1, w - 1), _row(h - 1, 1, w - 1)],
        "O": lambda: [_col(0, 0, h - 1), _row(0, 1, w - 2), _col(w - 1, 0, h - 1), _row(h - 1, 1, w - 2)],
        "S": lambda: [_row(h - 1, 0, w - 1), _col(0, m + 1, h - 2), _row(m, 0, w - 1),
                      _col(w - 1, 1, m - 1), _row(0, 0, w - 1)],
        "plus": lambda: [_row(m, 0, w - 1), _col(c, 0, m - 1), _col(c, m + 1, h - 1)],
    }
    if category not in shapes:
        raise ValueError(f"unknown letter {category!r} (choose from: {', '.join(CATEGORIES)})")
    return [b for b in shapes[category]() if b]


@dataclass(frozen=True)
class Letter:
    """A designed letter: per cube its centre (object frame), bar index, mass and friction."""

    category: str
    size: float  # cube edge, metres
    centres: np.ndarray  # (n, 3)
    bar: np.ndarray  # (n,) bar index of each cube
    mass: np.ndarray  # (n,) kg
    friction: np.ndarray  # (n,)

    @property
    def total_mass(self) -> float:
        return float(self.mass.sum())

    @property
    def com(self) -> np.ndarray:
        return self.mass @ self.centres / self.mass.sum()

    def physics(self) -> dict:
        """The physical parameters, JSON-able (for analysis only)."""
        return {"kind": "letter", "cube_size": self.size, "total_mass": self.total_mass,
                "com": self.com.tolist(), "centres": self.centres.round(6).tolist(),
                "bar": self.bar.tolist(), "mass": self.mass.tolist(), "friction": self.friction.tolist()}

    def urdf(self) -> str:
        return to_urdf(self)


def _rng(category: str, instance: int, seed: int) -> np.random.Generator:
    key = (CATEGORIES.index(category), instance)
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0x1E77E2, *key)))


def make_letter(category: str, instance: int, seed: int = 0, homogeneous: bool = False) -> Letter:
    """Letter ``instance`` of ``category``: the same arguments give the same object; the
    homogeneous twin has the same geometry (all draws are made either way)."""
    if category not in CATEGORIES:
        raise ValueError(f"unknown letter {category!r} (choose from: {', '.join(CATEGORIES)})")
    rng = _rng(category, instance, seed)
    w = int(rng.integers(WIDTH_CUBES[0], WIDTH_CUBES[1] + 1))
    h = int(rng.integers(HEIGHT_CUBES[0], HEIGHT_CUBES[1] + 1))
    size = float(rng.uniform(*CUBE_SIZE))
    cells = [(cell, k) for k, bar in enumerate(bars(category, w, h)) for cell in bar]
    n = len(cells)
    density = np.exp(rng.uniform(np.log(DENSITY[0]), np.log(DENSITY[1]), n))
    friction = rng.uniform(*FRICTION, n)
    if homogeneous:
        density = np.full(n, HOMOGENEOUS_DENSITY)
        friction = np.full(n, HOMOGENEOUS_FRICTION)
    return letter_from_cells(category, size, [c for c, _ in cells], [k for _, k in cells],
                             density * size**3, friction)


def letter_from_cells(category: str, size: float, cells: list[Cell], bar: list[int],
                      mass: np.ndarray, friction: np.ndarray) -> Letter:
    """A letter of the given grid cells (used by tests to design a bar with a heavy end)."""
    grid = np.asarray(cells, dtype=np.float64)
    centre = (grid.min(0) + grid.max(0)) / 2
    xy = (grid - centre) * size
    centres = np.column_stack([xy, np.full(len(cells), size / 2)])
    return Letter(category, size, centres, np.asarray(bar), np.asarray(mass, dtype=np.float64),
                  np.asarray(friction, dtype=np.float64))


def to_urdf(letter: Letter) -> str:
    """One link per cube, each fixed to the first: per-link mass, inertia and friction."""
    s = letter.size
    links, joints = [], []
    root = letter.centres[0]
    for i, (c, m, mu) in enumerate(zip(letter.centres, letter.mass, letter.friction, strict=True)):
        inertia = m * s * s / 6.0
        links.append(
            f'  <link name="cube{i}">\n'
            f'    <contact><lateral_friction value="{mu:.6f}"/></contact>\n'
            f'    <inertial><origin xyz="0 0 0"/><mass value="{m:.9g}"/>'
            f'<inertia ixx="{inertia:.9g}" ixy="0" ixz="0" iyy="{inertia:.9g}" iyz="0" izz="{inertia:.9g}"/>'
            '</inertial>\n'
            f'    <visual><geometry><box size="{s:.6f} {s:.6f} {s:.6f}"/></geometry></visual>\n'
            f'    <collision><geometry><box size="{s:.6f} {s:.6f} {s:.6f}"/></geometry></collision>\n'
            '  </link>\n')
        if i:
            d = c - root
            joints.append(
                f'  <joint name="bar{letter.bar[i]}_cube{i}" type="fixed">'
                f'<parent link="cube0"/><child link="cube{i}"/>'
                f'<origin xyz="{d[0]:.6f} {d[1]:.6f} {d[2]:.6f}"/></joint>\n')
    return (f'<?xml version="1.0"?>\n<robot name="letter_{letter.category}">\n'
            + "".join(links) + "".join(joints) + "</robot>\n")
