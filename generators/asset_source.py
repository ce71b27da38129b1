"""Where a recipe's objects come from: the procedural library, or a folder of meshes (``--assets DIR``).

Both give an `Asset` in the canonical frame (metres, z up, x forward, origin at the bounding-box
centre) for ``(category, instance, seed)``. A folder is ShapeNetCore v2's layout or
``category/*.obj`` (`assets.folder.MeshFolder`); it may name its categories as it likes, so its
categories and instance counts are checked when a recipe plans, not when its config is made.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

from assets.procedural import CATEGORIES
from generators.errors import UsageError

if TYPE_CHECKING:  # trimesh behind these is slow to import; `mvgen list` must stay instant
    from assets.folder import MeshFolder
    from assets.procedural.asset import Asset


@lru_cache(maxsize=4)
def mesh_folder(root: str) -> MeshFolder:
    """The folder of meshes at ``root``, indexed once per process."""
    from assets.folder import MeshFolder

    if not Path(root).is_dir():
        raise UsageError(f"--assets {root}: no such folder")
    return MeshFolder(root)


def make_object(category: str, instance: int, seed: int, assets: str | None = None,
                normalize: bool = False) -> Asset:
    """Instance ``instance`` of ``category``: the library's, or the folder ``assets``'s."""
    if assets is None:
        from assets.procedural import make_object as make_procedural

        return make_procedural(category, instance, seed, normalize=normalize)
    return mesh_folder(assets).make_object(category, instance, seed, normalize=normalize)


def check_categories(train: tuple[str, ...], test: tuple[str, ...], assets: str | None) -> None:
    """Config-time checks: some training categories, none also a test category, and (for the
    library) only categories it has."""
    if not train:
        raise UsageError("--train-categories must name at least one category")
    if set(train) & set(test):
        raise UsageError(f"categories in both --train-categories and --test-categories: "
                         f"{', '.join(sorted(set(train) & set(test)))}")
    if assets is None:  # a user folder may name its categories as it likes; checked in plan()
        unknown = [c for c in (*train, *test) if c not in CATEGORIES]
        if unknown:
            raise UsageError(f"unknown category {unknown[0]!r} (see: mvgen assets list)")


def check_assets(assets: str | None, needed: dict[str, int]) -> None:
    """Fail early (in the planning process) if ``--assets DIR`` lacks a category or instances."""
    if assets is None:
        return
    folder = mesh_folder(assets)
    for category, count in needed.items():
        have = folder.count(category) if category in folder.categories else 0
        if have < count:
            raise UsageError(f"--assets {assets}: category {category!r} has {have} meshes, "
                             f"this config needs {count}")
