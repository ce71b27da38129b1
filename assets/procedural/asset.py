"""The types a category builds and the library returns: `Part`, `Symmetry` and `Asset`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from assets.procedural import measures, primitives
from assets.procedural.materials import Material
from assets.procedural.seeding import KEYPOINT_STREAM, instance_rng

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}

# Points drawn on the surface to choose the keypoints from.
_KEYPOINT_CANDIDATES = 2048


@dataclass(frozen=True, eq=False)
class Part:
    """A named piece of an asset (``"body"``, ``"handle"``, ``"wheel_fl"``) with one material.

    Names are unique within an asset. The mesh is in metres; builders may place parts anywhere,
    the library recentres and rescales the whole asset afterwards.
    """

    name: str
    mesh: trimesh.Trimesh
    material: Material


@dataclass(frozen=True)
class Symmetry:
    """Rotational symmetry of an asset's shape about an axis through its origin.

    kind: "none", "discrete" (``order`` rotations by 2*pi/order look the same) or "continuous"
    (any rotation about ``axis`` does). Use the constructors: `Symmetry.none()`,
    `Symmetry.discrete("z", 4)`, `Symmetry.continuous("z")`.
    """

    kind: Literal["none", "discrete", "continuous"]
    axis: tuple[float, float, float] | None = None
    order: int | None = None

    def __post_init__(self) -> None:
        ok = {
            "none": self.axis is None and self.order is None,
            "discrete": self.axis is not None and self.order is not None and self.order >= 2,
            "continuous": self.axis is not None and self.order is None,
        }
        if not ok.get(self.kind, False):
            raise ValueError(f"invalid symmetry {self!r}")

    @staticmethod
    def none() -> Symmetry:
        return Symmetry("none")

    @staticmethod
    def discrete(axis: str | tuple[float, float, float], order: int) -> Symmetry:
        return Symmetry("discrete", _axis(axis), int(order))

    @staticmethod
    def continuous(axis: str | tuple[float, float, float]) -> Symmetry:
        return Symmetry("continuous", _axis(axis))

    def rotations(self, samples: int = 36) -> np.ndarray:
        """(K, 3, 3) rotations that leave the shape unchanged (identity first); a continuous
        symmetry is sampled at ``samples`` angles."""
        if self.kind == "none":
            return np.eye(3)[None]
        count = self.order if self.kind == "discrete" else samples
        angles = 2.0 * np.pi * np.arange(count) / count
        return np.stack([primitives.rotation(a, self.axis) for a in angles])


def _axis(axis: str | tuple[float, float, float]) -> tuple[float, float, float]:
    v = np.asarray(_AXES[axis] if isinstance(axis, str) else axis, dtype=np.float64)
    v = v / np.linalg.norm(v)
    return (float(v[0]), float(v[1]), float(v[2]))


def rotational_symmetry(parts: Sequence[Part], segments: int) -> Symmetry:
    """The largest rotation group about z (through the bbox centre) that maps the parts'
    vertices onto themselves, for a category whose symmetry varies with its style.

    ``segments`` is the segment count of the category's round pieces: invariance under
    2*pi/segments counts as continuous. Otherwise orders 8, 6, 5, 4, 3 and 2 are tried in turn.
    """
    v = np.concatenate([p.mesh.vertices for p in parts])
    v = v - (v.min(0) + v.max(0)) / 2.0
    tree = cKDTree(v)
    tol = 1e-6 * float(np.ptp(v, 0).max())
    probe = v[:: max(len(v) // 64, 1)]  # most orders already fail on a few vertices

    def invariant(order: int) -> bool:
        turn = primitives.rotation(2.0 * np.pi / order, "z").T
        for points in (probe, v):
            distance, _ = tree.query(points @ turn, distance_upper_bound=tol * 2)
            if not np.all(distance < tol):
                return False
        return True

    if invariant(segments):
        return Symmetry.continuous("z")
    for order in (8, 6, 5, 4, 3, 2):
        if invariant(order):
            return Symmetry.discrete("z", order)
    return Symmetry.none()


@dataclass(frozen=True, eq=False)
class Asset:
    """One object instance in its canonical frame.

    Frame: z up, x forward, origin at the centre of the axis-aligned bounding box. Coordinates
    are metres times ``scale``: ``scale == 1`` for real size, ``1 / diagonal`` for
    `normalized` copies. Derived quantities are computed on first use and cached.
    """

    category: str
    instance: int
    seed: int
    parts: tuple[Part, ...]
    symmetry: Symmetry
    scale: float = 1.0
    _source: tuple[Asset, float] | None = field(default=None, repr=False)

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """All parts in one mesh, parts in order (see `face_part`)."""
        return primitives.merge([p.mesh for p in self.parts])

    @cached_property
    def face_part(self) -> np.ndarray:
        """(F,) index into `parts` of each face of `mesh` (to look up its material)."""
        counts = [len(p.mesh.faces) for p in self.parts]
        return np.repeat(np.arange(len(self.parts)), counts)

    @cached_property
    def bounds(self) -> np.ndarray:
        """(2, 3) minimum and maximum corner of the bounding box."""
        v = self.mesh.vertices
        return np.stack([v.min(0), v.max(0)])

    @property
    def extents(self) -> np.ndarray:
        """(3,) size of the bounding box along x, y, z."""
        return self.bounds[1] - self.bounds[0]

    @cached_property
    def diameter(self) -> float:
        """Largest distance between two points of the object (exact, over its vertices)."""
        if self._source is not None:
            return self._source[0].diameter * self._source[1]
        return measures.diameter(self.mesh.vertices)

    @cached_property
    def keypoints(self) -> np.ndarray:
        """(9, 3): 8 farthest-point samples on the surface, then the bounding-box centre."""
        if self._source is not None:
            return self._source[0].keypoints * self._source[1]
        rng = instance_rng(self.category, self.instance, self.seed, KEYPOINT_STREAM)
        mesh = self.mesh
        candidates = measures.sample_surface(mesh.vertices, mesh.faces, _KEYPOINT_CANDIDATES, rng)
        centre = self.bounds.mean(0)
        return np.vstack([measures.farthest_points(candidates, 8, centre), centre])

    @cached_property
    def collision_hulls(self) -> tuple[trimesh.Trimesh, ...]:
        """Convex pieces for physics engines, one hull per part (pybullet: one
        ``GEOM_MESH`` per hull; mujoco: one mesh geom per hull, e.g. exported as OBJ)."""
        return tuple(primitives.convex_hull(p.mesh.vertices) for p in self.parts)

    def part(self, name: str) -> Part:
        """The part called ``name``."""
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(f"{self.category} has no part {name!r}")

    def normalized(self) -> Asset:
        """A copy scaled about the origin to a bounding-box diagonal of 1."""
        return self.rescaled(1.0 / float(np.linalg.norm(self.extents)))

    def rescaled(self, factor: float) -> Asset:
        """A copy scaled about the origin by ``factor`` (materials' patterns scale with it)."""
        if not factor > 0.0:
            raise ValueError(f"scale factor must be positive, got {factor!r}")
        parts = tuple(
            Part(p.name, primitives.scale(p.mesh, factor), p.material.scaled(factor)) for p in self.parts
        )
        source, base = self._source if self._source is not None else (self, 1.0)
        return Asset(
            self.category,
            self.instance,
            self.seed,
            parts,
            self.symmetry,
            self.scale * factor,
            (source, base * factor),
        )
