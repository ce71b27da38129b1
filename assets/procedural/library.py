"""Looking up categories and making instances: `make_object` and `category_spec`."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from assets.procedural import primitives
from assets.procedural.asset import Asset, Part, Symmetry
from assets.procedural.categories import NAMES
from assets.procedural.errors import AssetError
from assets.procedural.seeding import instance_rng

CATEGORIES: tuple[str, ...] = tuple(sorted(NAMES))

_SIZE_AXES = {"x": 0, "y": 1, "z": 2, "max": None}


@dataclass(frozen=True)
class CategorySpec:
    """What a category module declares (see `assets.procedural.categories`)."""

    name: str
    size_range: tuple[float, float]
    size_axis: str
    symmetry: Symmetry | Callable[[list[Part]], Symmetry]
    build: Callable[[np.random.Generator], list[Part]]


_SPECS: dict[str, CategorySpec] = {}


def category_spec(category: str) -> CategorySpec:
    """The declaration of ``category``, importing its builder module on first use."""
    if category not in CATEGORIES:
        raise AssetError(f"unknown category {category!r} (choose from: {', '.join(CATEGORIES)})")
    if category not in _SPECS:
        module = importlib.import_module(f"assets.procedural.categories.{category}")
        _SPECS[category] = _read_spec(category, module)
    return _SPECS[category]


def _read_spec(name: str, module: ModuleType) -> CategorySpec:
    try:
        lo, hi = (float(v) for v in module.SIZE_RANGE)
        spec = CategorySpec(name, (lo, hi), module.SIZE_AXIS, module.SYMMETRY, module.build)
    except (AttributeError, TypeError, ValueError) as exc:
        raise AssetError(f"category module {module.__name__} is incomplete: {exc}") from exc
    if not 0.0 < lo <= hi or spec.size_axis not in _SIZE_AXES or not callable(spec.build):
        raise AssetError(f"category module {module.__name__} has an invalid declaration")
    return spec


def make_object(category: str, instance: int, seed: int = 0, normalize: bool = False) -> Asset:
    """Instance ``instance`` of ``category`` for dataset seed ``seed``, in its canonical frame.

    The builder draws from ``SeedSequence(seed, spawn_key=(crc32(category), instance))``, so the
    same arguments give byte-identical meshes on the same platform. The library then moves the
    bounding-box centre to the origin and scales the asset uniformly so that its extent along
    the category's ``SIZE_AXIS`` is a size drawn uniformly from ``SIZE_RANGE`` (drawn first, from
    the same generator). ``normalize=True`` returns `Asset.normalized` (unit bbox diagonal).
    """
    spec = category_spec(category)
    for name, value in (("instance", instance), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
            raise AssetError(f"{name} must be a non-negative integer, got {value!r}")
    rng = instance_rng(category, int(instance), int(seed))
    size = float(rng.uniform(*spec.size_range))
    parts = _canonical(spec, _checked(spec, spec.build(rng)), size)
    symmetry = spec.symmetry if isinstance(spec.symmetry, Symmetry) else spec.symmetry(parts)
    asset = Asset(category, int(instance), int(seed), tuple(parts), symmetry)
    return asset.normalized() if normalize else asset


def _checked(spec: CategorySpec, parts: list[Part]) -> list[Part]:
    names = [p.name for p in parts] if isinstance(parts, list | tuple) else None
    if not names or not all(isinstance(p, Part) for p in parts):
        raise AssetError(f"{spec.name}.build must return a non-empty list of Part")
    if len(set(names)) != len(names):
        raise AssetError(f"{spec.name}.build returned duplicate part names {names}")
    for p in parts:
        if len(p.mesh.faces) == 0 or not np.isfinite(p.mesh.vertices).all():
            raise AssetError(f"{spec.name}.build returned an empty or non-finite part {p.name!r}")
    return list(parts)


def _canonical(spec: CategorySpec, parts: list[Part], size: float) -> list[Part]:
    vertices = np.concatenate([p.mesh.vertices for p in parts])
    lo, hi = vertices.min(0), vertices.max(0)
    axis = _SIZE_AXES[spec.size_axis]
    extent = float((hi - lo).max() if axis is None else (hi - lo)[axis])
    if not extent > 0.0:
        raise AssetError(f"{spec.name}.build returned a shape with no {spec.size_axis} extent")
    factor = size / extent
    matrix = np.diag([factor, factor, factor, 1.0])
    matrix[:3, 3] = -factor * (lo + hi) / 2.0
    # Texture scales are real-world metres already, so materials are kept as drawn.
    return [Part(p.name, primitives.transform(p.mesh, matrix), p.material) for p in parts]
