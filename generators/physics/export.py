"""``mvgen export assets``: the URDF / MJCF files behind a grasp dataset, one per object."""

from __future__ import annotations

import os
from pathlib import Path

from generators.dataset import Dataset
from generators.errors import UsageError
from generators.registry import resolve
from generators.storage import staged_folder


def export_assets(dataset: Dataset, out: str | os.PathLike[str]) -> int:
    """Write ``out/<split>/<category>/<category>-NNNN.urdf|.xml`` for every object of the dataset,
    all at once (a temporary folder renamed into place); returns the number of files."""
    from generators.physics.trials import GraspRecipe

    card = dataset.card
    try:
        recipe = resolve(card.recipe_ref)()
    except UsageError as exc:
        raise UsageError(f"cannot load the recipe of {card.name}: {exc}") from exc
    if not isinstance(recipe, GraspRecipe):
        raise UsageError(f"{card.name} is a {card.recipe} dataset; only grasp datasets (letters, bottles) "
                         "have physics assets to export")
    target = Path(out)
    if target.exists() and any(target.iterdir()):
        raise UsageError(f"{target} exists and is not empty")
    config = recipe.Config.from_dict(card.config)
    count = 0
    with staged_folder(target, ".tmp-export-") as staging:
        for split, objects in recipe.splits(config).items():
            for category, instance in objects:
                obj = recipe.make_object(category, instance, config.asset_seed, config.homogeneous)
                # the file of the dataset's own engine: MJCF for bottles (they have a URDF too)
                text, suffix = (obj.mjcf(), ".xml") if hasattr(obj, "mjcf") else (obj.urdf(), ".urdf")
                path = staging / split / category / f"{category}-{instance:04d}{suffix}"
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(text)
                count += 1
    return count
