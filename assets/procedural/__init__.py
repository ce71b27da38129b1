"""The procedural object library: parametric categories that replace ShapeNet.

    from assets.procedural import CATEGORIES, make_object
    asset = make_object("mug", instance=3, seed=0)       # real size, metres
    asset.mesh, asset.parts, asset.keypoints, asset.diameter, asset.symmetry
    unit = make_object("car", 7, normalize=True)          # bbox diagonal 1

Canonical frame: metres, z up, x forward, origin at the bounding-box centre. Categories are
builder modules in `assets.procedural.categories`; primitives for writing one are in
`assets.procedural.primitives`, materials in `assets.procedural.materials`.

Importing this package is cheap (no trimesh, scipy, pyrender, torch or bpy): everything but
`CATEGORIES` and `AssetError` is loaded on first attribute access.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from assets.procedural.categories import NAMES as _NAMES
from assets.procedural.errors import AssetError

if TYPE_CHECKING:
    from assets.procedural.asset import Asset, Part, Symmetry
    from assets.procedural.library import CategorySpec, category_spec, make_object
    from assets.procedural.materials import Material

CATEGORIES: tuple[str, ...] = tuple(sorted(_NAMES))

_LAZY = {
    "Asset": "assets.procedural.asset",
    "Part": "assets.procedural.asset",
    "Symmetry": "assets.procedural.asset",
    "Material": "assets.procedural.materials",
    "CategorySpec": "assets.procedural.library",
    "category_spec": "assets.procedural.library",
    "make_object": "assets.procedural.library",
}

__all__ = [
    "CATEGORIES",
    "Asset",
    "AssetError",
    "CategorySpec",
    "Material",
    "Part",
    "Symmetry",
    "category_spec",
    "make_object",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
