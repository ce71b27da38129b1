"""Bottles: MJCF objects of stacked cylindrical components (base, body rings, shoulder, neck, cap).

Eight bottle shapes are the categories. An instance scales every component by its own factor in
[0.8, 1.2] (radius and length) and gives it its own density and friction; a random contiguous run of
components is denser and grippier, as in a partly filled real bottle. With ``homogeneous=True`` the
same geometry gets one density and one friction. A bottle lies on its side: its axis is the object
frame's x axis at the height of its widest component, origin at the bounding box centre in x and
y, bottom at z = 0. Geoms carry ``priority="1"`` so a contact uses the bottle's friction, not the
finger's, and ``condim="4"`` so a finger pad resists turning (torsional friction). `Bottle.urdf` is
the same bottle for pybullet (`pybullet_gripper.BulletBottleSim`: cross-simulator transfer).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Per shape, the components from base to cap: (name, length, radius) in metres.
_BODY = "body"
SHAPES: dict[str, tuple[tuple[str, float, float], ...]] = {
    "bottle_1": (("base", .02, .029), *[(_BODY, .03, .03)] * 5, ("shoulder", .02, .022),
                 ("neck", .025, .012), ("cap", .015, .014)),  # water bottle
    "bottle_2": (("base", .015, .026), *[(_BODY, .035, .027)] * 4, ("shoulder", .03, .018),
                 ("neck", .04, .011), ("cap", .012, .012)),  # wine bottle
    "bottle_3": (("base", .02, .03), *[(_BODY, .025, .03)] * 3, ("shoulder", .015, .02),
                 ("neck", .01, .015), ("cap", .02, .017)),  # short squat jar-like bottle
    "bottle_4": (("base", .02, .022), *[(_BODY, .03, .024)] * 6, ("neck", .02, .01),
                 ("cap", .018, .012)),  # slim sports bottle
    "bottle_5": (("base", .025, .03), (_BODY, .03, .028), (_BODY, .03, .024), (_BODY, .03, .028),
                 (_BODY, .03, .03), ("shoulder", .02, .02), ("cap", .03, .02)),  # waisted bottle
    "bottle_6": (("base", .02, .028), *[(_BODY, .04, .029)] * 3, ("shoulder", .025, .02),
                 ("neck", .03, .013), ("cap", .02, .015)),  # milk bottle
    "bottle_7": (("base", .01, .025), *[(_BODY, .03, .026)] * 4, ("shoulder", .01, .02),
                 ("cap", .04, .018)),  # spray bottle with a long cap
    "bottle_8": (("base", .03, .03), *[(_BODY, .03, .03)] * 2, ("shoulder", .02, .025),
                 ("shoulder", .02, .018), ("neck", .02, .012), ("cap", .01, .014)),  # flask
}
CATEGORIES = tuple(SHAPES)
SCALE = (0.8, 1.2)
DENSITY = (200.0, 600.0)  # kg/m^3, light components (a mostly empty bottle, solid-equivalent)
DENSE_DENSITY = (1200.0, 3000.0)  # the filled, denser region
FRICTION = (0.2, 0.5)
DENSE_FRICTION = (0.7, 1.0)
HOMOGENEOUS_DENSITY = 800.0
HOMOGENEOUS_FRICTION = 0.6
TORSION = 0.01  # torsional friction per unit of sliding friction: a ~1 cm contact patch, metres


@dataclass(frozen=True)
class Bottle:
    """A designed bottle: per component its name, axial centre x, length, radius, density, friction."""

    category: str
    names: tuple[str, ...]
    x: np.ndarray  # (n,) axial centres in the object frame
    length: np.ndarray
    radius: np.ndarray
    density: np.ndarray
    friction: np.ndarray
    dense: np.ndarray  # (n,) bool: in the denser, grippier region

    @property
    def axis_height(self) -> float:
        return float(self.radius.max())

    @property
    def masses(self) -> np.ndarray:
        return self.density * np.pi * self.radius**2 * self.length

    @property
    def total_mass(self) -> float:
        return float(self.masses.sum())

    @property
    def com(self) -> np.ndarray:
        m = self.masses
        return np.array([m @ self.x / m.sum(), 0.0, self.axis_height])

    def physics(self) -> dict:
        return {"kind": "bottle", "total_mass": self.total_mass, "com": self.com.tolist(),
                "names": list(self.names), "x": self.x.round(6).tolist(),
                "length": self.length.round(6).tolist(), "radius": self.radius.round(6).tolist(),
                "mass": self.masses.tolist(), "density": self.density.tolist(),
                "friction": self.friction.tolist(), "dense": self.dense.tolist()}

    def body_xml(self, pos: tuple[float, float, float] = (0.0, 0.0, 0.0), yaw: float = 0.0) -> str:
        """The ``<body>`` element: a free joint and one cylinder geom per component."""
        geoms = []
        for i in range(len(self.names)):
            mu = self.friction[i]
            geoms.append(
                f'      <geom name="{self.names[i]}{i}" type="cylinder" '
                f'size="{float(self.radius[i])!r} {float(self.length[i] / 2)!r}" '
                f'pos="{float(self.x[i])!r} 0 {self.axis_height!r}" zaxis="1 0 0" '
                f'density="{float(self.density[i])!r}" '
                f'friction="{float(mu)!r} {float(mu * TORSION)!r} 0.0001" '
                f'condim="4" priority="1" rgba="{0.9 if self.dense[i] else 0.4} 0.5 0.3 1"/>\n')
        return (f'    <body name="bottle" pos="{pos[0]:.6f} {pos[1]:.6f} {pos[2]:.6f}" '
                f'euler="0 0 {yaw:.6f}">\n      <freejoint name="bottle"/>\n'
                + "".join(geoms) + "    </body>\n")

    def urdf(self) -> str:
        """The same bottle for pybullet (cross-simulator transfer): one link per component, fixed to
        the first (the base link, at the first component's centre), with mujoco's mass (density
        times volume), solid-cylinder inertia and its sliding, torsional and rolling friction."""
        links, joints = [], []
        for i in range(len(self.names)):
            r, h, mu = float(self.radius[i]), float(self.length[i]), float(self.friction[i])
            m = float(self.masses[i])
            axial, transverse = m * r * r / 2, m * (3 * r * r + h * h) / 12
            shape = (f'<origin xyz="0 0 0" rpy="0 {np.pi / 2!r} 0"/>'
                     f'<geometry><cylinder radius="{r!r}" length="{h!r}"/></geometry>')
            links.append(
                f'  <link name="{self.names[i]}{i}">\n'
                f'    <contact><lateral_friction value="{mu!r}"/>'
                f'<spinning_friction value="{mu * TORSION!r}"/><rolling_friction value="0.0001"/></contact>\n'
                f'    <inertial><origin xyz="0 0 0"/><mass value="{m!r}"/><inertia ixx="{axial!r}" ixy="0" '
                f'ixz="0" iyy="{transverse!r}" iyz="0" izz="{transverse!r}"/></inertial>\n'
                f'    <visual>{shape}</visual>\n    <collision>{shape}</collision>\n  </link>\n')
            if i:
                joints.append(
                    f'  <joint name="joint{i}" type="fixed"><parent link="{self.names[0]}0"/>'
                    f'<child link="{self.names[i]}{i}"/>'
                    f'<origin xyz="{float(self.x[i] - self.x[0])!r} 0 0"/></joint>\n')
        return (f'<?xml version="1.0"?>\n<robot name="{self.category}">\n' + "".join(links)
                + "".join(joints) + "</robot>\n")

    def mjcf(self) -> str:
        """A standalone MJCF file holding the bottle alone."""
        return (f'<mujoco model="{self.category}">\n  <compiler angle="radian"/>\n  <worldbody>\n'
                + self.body_xml() + "  </worldbody>\n</mujoco>\n")


def _rng(category: str, instance: int, seed: int) -> np.random.Generator:
    key = (CATEGORIES.index(category), instance)
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0xB0771E, *key)))


def make_bottle(category: str, instance: int, seed: int = 0, homogeneous: bool = False) -> Bottle:
    """Bottle ``instance`` of ``category``; the homogeneous twin has the same geometry."""
    if category not in SHAPES:
        raise ValueError(f"unknown bottle {category!r} (choose from: {', '.join(CATEGORIES)})")
    rng = _rng(category, instance, seed)
    parts = SHAPES[category]
    n = len(parts)
    scale = rng.uniform(*SCALE, n)
    length = np.array([p[1] for p in parts]) * scale
    radius = np.array([p[2] for p in parts]) * scale
    start = int(rng.integers(n))
    run = int(rng.integers(1, max(2, n // 2) + 1))
    # The filled region is one contiguous run of components (cut short at the cap).
    dense = np.zeros(n, bool)
    dense[start:start + run] = True
    density = np.where(dense, rng.uniform(*DENSE_DENSITY, n), rng.uniform(*DENSITY, n))
    friction = np.where(dense, rng.uniform(*DENSE_FRICTION, n), rng.uniform(*FRICTION, n))
    if homogeneous:
        density = np.full(n, HOMOGENEOUS_DENSITY)
        friction = np.full(n, HOMOGENEOUS_FRICTION)
        dense = np.zeros(n, bool)
    ends = np.cumsum(length)
    x = ends - length / 2 - ends[-1] / 2
    return Bottle(category, tuple(p[0] for p in parts), x, length, radius, density, friction, dense)
