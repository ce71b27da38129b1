"""Pascal1D (Yin et al. 2020; thesis, chapter 3), rebuilt on the procedural library.

65 objects from 10 categories (airplane, bicycle, vessel, bus, car, chair, table, motorcycle, sofa,
display): 50 for training and the other 15 for testing. 100 grey 128x128 images per object with a
random azimuth on a blank background; the label is the azimuth normalised to [0, 10).

Choices the thesis leaves open:

- As in Yin et al., every object has its own random canonical azimuth and the label is the azimuth
  relative to it (otherwise a model could memorise each object's orientation); ``azimuth`` stores
  it in radians next to the normalised label.
- Objects are dealt to the categories in turn (object k is instance k // 10 of category k % 10), so
  the 50 training objects are five per category; the next 15 are the test split, ``test_ic``
  (unseen objects of the training categories; Pascal1D has no cross-category split).
- The thesis has no validation split, but `mvbench` selects on one: ``val_objects`` (10) more
  objects, dealt after the test objects, form ``val_ic``. Training and test sets are the thesis'.
- Camera 30 degrees above the horizon, 1.8 m from the unit-diagonal object; white background.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from generators import asset_source
from generators.datasets import turntable
from generators.datasets.shapenet1d import ELEVATION, draw_angle
from generators.features import Array, Image, Value
from generators.recipe import Recipe, RecipeConfig, Sample, ShardSpec
from generators.splits import chunks

PASCAL_CATEGORIES = ("airplane", "bicycle", "vessel", "bus", "car", "chair", "table", "motorcycle", "sofa",
                     "display")
LABEL_RANGE = 10.0  # the label is azimuth / (2 pi) * LABEL_RANGE


@dataclass(frozen=True)
class Pascal1DConfig(RecipeConfig):
    categories: tuple[str, ...] = PASCAL_CATEGORIES
    train_objects: int = field(default=10, metadata={"help": "training objects in all (paper: 50)", "min": 1})
    test_objects: int = field(default=3, metadata={"help": "test objects in all (paper: 15)"})
    val_objects: int = field(default=2, metadata={"help": "validation objects in all (not in the thesis)"})
    views: int = field(default=100, metadata={"help": "images per object", "min": 1})
    size: int = field(default=128, metadata={"help": "image side in pixels (grey)", "min": 16})
    renderer: Literal["raster", "cycles"] = field(default="raster", metadata={"help": "render backend"})
    assets: str | None = field(default=None, metadata={
        "help": "a folder of meshes (ShapeNetCore v2 or category/*.obj) instead of the procedural library"})
    asset_seed: int = field(default=0, metadata={"help": "seed of the procedural object library"})
    objects_per_shard: int = field(default=15, metadata={"help": "objects per shard", "min": 1})

    PRESETS = {
        "tiny": {"train_objects": 4, "test_objects": 2, "val_objects": 2, "views": 3, "size": 64},
        "small": {},  # a fifth of the objects: a tenth would leave categories without training objects
        "paper": {"train_objects": 50, "test_objects": 15, "val_objects": 10},
    }

    def __post_init__(self) -> None:
        asset_source.check_categories(self.categories, (), self.assets)


def pascal_splits(config: Pascal1DConfig) -> dict[str, list[tuple[str, int]]]:
    n = len(config.categories)
    deal = [(config.categories[k % n], k // n)
            for k in range(config.train_objects + config.test_objects + config.val_objects)]
    a, b = config.train_objects, config.train_objects + config.test_objects
    splits = {"train": deal[:a], "val_ic": deal[b:], "test_ic": deal[a:b]}
    return {name: objects for name, objects in splits.items() if objects}


class Pascal1D(Recipe):
    name = "pascal1d"
    version = "1.0.0"
    description = "Pascal1D-style azimuth regression, 65 objects of 10 categories (grey 128x128)"
    Config = Pascal1DConfig

    def features(self, config: Pascal1DConfig):
        return {
            "image": Image(1),
            "azimuth_norm": Value("float64"),  # the label: relative azimuth scaled to [0, 10)
            "azimuth": Value("float64"),  # the same in radians, [0, 2*pi)
            "category": Value("string"), "object": Value("int64"), "view": Value("int64"),
            "R": Array("float64", (3, 3)), "t": Array("float64", (3,)), "K": Array("float64", (3, 3)),
            "canonical_R": Array("float64", (3, 3)),
        }

    def num_rows(self, config: Pascal1DConfig) -> int:
        return (config.train_objects + config.test_objects + config.val_objects) * config.views

    def plan(self, config: Pascal1DConfig) -> list[ShardSpec]:
        splits = pascal_splits(config)
        needed: dict[str, int] = {}
        for category, instance in (o for objects in splits.values() for o in objects):
            needed[category] = max(needed.get(category, 0), instance + 1)
        asset_source.check_assets(config.assets, needed)
        return [ShardSpec(split, len(group) * config.views, group)
                for split, objects in splits.items() for group in chunks(objects, config.objects_per_shard)]

    def make_shard(self, config: Pascal1DConfig, spec: ShardSpec, rng: np.random.Generator
                   ) -> Iterator[Sample]:
        def angles(r: np.random.Generator) -> tuple[float, float]:
            return r.uniform(0.0, 2.0 * np.pi), 0.0

        for v, _ in turntable.orbit(spec.payload, config, rng, angles, base_elevation=ELEVATION):
            yield {"image": turntable.grey(v.frame.rgb),
                   "azimuth_norm": v.azimuth / (2 * np.pi) * LABEL_RANGE, "azimuth": v.azimuth,
                   "category": v.category, "object": v.instance, "view": v.index,
                   "R": v.R, "t": v.t, "K": v.K, "canonical_R": v.canonical_R}

    def label_conventions(self, config: Pascal1DConfig) -> dict[str, dict]:
        return {"azimuth_norm": {"range": [0.0, LABEL_RANGE], "period": LABEL_RANGE}}

    def caption(self, row: Sample) -> str:
        label = row.get("azimuth_norm", float("nan"))
        return f"{row.get('category', '')} y={label:.2f}"

    def annotate(self, image: np.ndarray, row: Sample) -> np.ndarray:
        return draw_angle(image, row["azimuth"]) if "azimuth" in row else image
