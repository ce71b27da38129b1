"""ShapeNet1D (thesis, chapter 3): the azimuth of an object relative to its own canonical pose.

Thirty categories: 27 for training and intra-category evaluation, with 50 training and 10 held-out
objects each, and 3 unseen ones (piano, bed, bus) with 20 objects each for cross-category
evaluation. Grey 128x128 images with a random azimuth; every object has its own random canonical
azimuth, and the label is the azimuth relative to it, in [0, 2*pi) radians. Training sets of
S / M / L = 10 / 30 / 50 objects per category (``--training-size``) share the same held-out objects.

Choices the thesis leaves open:

- 50 views per object (the thesis does not give the number).
- The 27 training categories are the library's 35 less the three unseen ones, the three with a
  rotational symmetry (basket, bottle, pillow: their azimuth is ill-defined) and the two that
  ShapeNetCore v2 has fewer than 60 models of (bicycle, cap), so ``--assets ShapeNetCore.v2`` can
  reproduce the paper preset.
- Camera 30 degrees above the horizon, 1.8 m from the unit-diagonal object; white background.
- The held-out objects of a category are split in half: val_ic (5) and test_ic (5).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Literal

import cv2
import numpy as np

from generators import asset_source
from generators.datasets import turntable
from generators.errors import UsageError
from generators.features import Array, Image, Value
from generators.recipe import Recipe, RecipeConfig, Sample, ShardSpec
from generators.splits import chunks, held_out_counts, object_splits

SHAPENET_TRAIN = (
    "airplane", "bag", "bathtub", "bench", "birdhouse", "bookshelf", "cabinet", "camera", "car",
    "chair", "display", "earphone", "helmet", "lamp", "laptop", "loudspeaker", "motorcycle", "mug",
    "printer", "remote", "rifle", "sofa", "table", "telephone", "train", "vessel", "washer",
)
SHAPENET_TEST = ("piano", "bed", "bus")
TRAINING_SIZES = {"S": 0.2, "M": 0.6, "L": 1.0}  # of the training objects: 10 / 30 / 50 of the paper's 50
ELEVATION = np.radians(30.0)


@dataclass(frozen=True)
class PoseSplitsConfig(RecipeConfig):
    """What ShapeNet1D and ShapeNet2D share: the categories, the object splits and the sources."""

    train_categories: tuple[str, ...] = SHAPENET_TRAIN
    test_categories: tuple[str, ...] = SHAPENET_TEST
    objects_per_category: int = field(default=7, metadata={
        "help": "objects per training category, training plus held out (paper: 60 = 50 + 10)", "min": 1})
    held_out_objects: int = field(default=2, metadata={
        "help": "held-out objects per training category, half val_ic, half test_ic (paper: 10)"})
    test_cc_objects: int = field(default=2, metadata={"help": "objects per unseen category (paper: 20)"})
    training_size: Literal["S", "M", "L"] = field(default="L", metadata={
        "help": "training objects kept per category: S/M/L = 1/5, 3/5, all (paper: 10/30/50)"})
    renderer: Literal["raster", "cycles"] = field(default="raster", metadata={"help": "render backend"})
    assets: str | None = field(default=None, metadata={
        "help": "a folder of meshes (ShapeNetCore v2 or category/*.obj) instead of the procedural library"})
    asset_seed: int = field(default=0, metadata={"help": "seed of the procedural object library"})
    objects_per_shard: int = field(default=20, metadata={"help": "objects per shard", "min": 1})


@dataclass(frozen=True)
class ShapeNet1DConfig(PoseSplitsConfig):
    views: int = field(default=50, metadata={"help": "images per object", "min": 1})
    size: int = field(default=128, metadata={"help": "image side in pixels (grey)", "min": 16})

    PRESETS = {
        "tiny": {"train_categories": ("car", "chair"), "test_categories": ("bus",),
                 "objects_per_category": 4, "held_out_objects": 2, "test_cc_objects": 2, "views": 3,
                 "size": 64},
        "small": {},
        "paper": {"objects_per_category": 60, "held_out_objects": 10, "test_cc_objects": 20},
    }

    def __post_init__(self) -> None:
        check_pose_config(self)


def check_pose_config(config) -> None:
    """Validation shared with ShapeNet2D (the same categories and splits)."""
    asset_source.check_categories(config.train_categories, config.test_categories, config.assets)
    if not 0 <= config.held_out_objects < config.objects_per_category:
        raise UsageError(f"--held-out-objects must be in [0, --objects-per-category), "
                         f"got {config.held_out_objects}")


def pose_splits(config) -> dict[str, list[tuple[str, int]]]:
    """The fixed splits, the training split cut to ``training_size`` per category (the first ones)."""
    splits = object_splits(config.train_categories, config.test_categories,
                           held_out_counts(config.objects_per_category, config.held_out_objects),
                           config.test_cc_objects)
    keep = training_objects(config)
    splits["train"] = [(c, i) for c, i in splits["train"] if i < keep]
    return splits


def training_objects(config) -> int:
    """Training objects kept per category: the ``training_size`` fraction, at least one."""
    n_train = config.objects_per_category - config.held_out_objects
    return min(n_train, max(1, round(TRAINING_SIZES[config.training_size] * n_train)))


def pose_rows(config) -> int:
    """The rows of `pose_plan`, in closed form."""
    objects = (len(config.train_categories) * (training_objects(config) + config.held_out_objects)
               + len(config.test_categories) * config.test_cc_objects)
    return objects * config.views


def pose_plan(config) -> list[ShardSpec]:
    splits = pose_splits(config)
    needed = dict.fromkeys(config.train_categories, config.objects_per_category)
    asset_source.check_assets(config.assets, {**needed, **dict.fromkeys(config.test_categories,
                                                                        config.test_cc_objects)})
    return [ShardSpec(split, len(group) * config.views, group)
            for split, objects in splits.items() for group in chunks(objects, config.objects_per_shard)]


def pose_dirname(name: str, config, preset: str) -> str:
    """``shapenet1d-small``, or ``shapenet1d-S-small`` for a smaller training set."""
    size = "" if config.training_size == "L" else config.training_size
    return "-".join(p for p in (name, size, preset) if p)


def draw_angle(image: np.ndarray, angle: float, colour=(220, 0, 0)) -> np.ndarray:
    """An arrow from the image centre, turned counter-clockwise by ``angle`` from pointing right."""
    h, w = image.shape[:2]
    centre = np.array([w / 2, h / 2])
    tip = centre + 0.4 * min(h, w) * np.array([np.cos(angle), -np.sin(angle)])
    cv2.arrowedLine(image, tuple(int(round(v)) for v in centre), tuple(int(round(v)) for v in tip),
                    colour, max(1, w // 64), cv2.LINE_AA, tipLength=0.25)
    return image


class ShapeNet1D(Recipe):
    name = "shapenet1d"
    version = "1.0.0"
    description = "Azimuth relative to a per-object canonical pose, 30 categories (grey 128x128)"
    Config = ShapeNet1DConfig

    def features(self, config: ShapeNet1DConfig):
        return {
            "image": Image(1),
            "azimuth": Value("float64"),  # the label: radians in [0, 2*pi), relative to canonical
            "category": Value("string"), "object": Value("int64"), "view": Value("int64"),
            "R": Array("float64", (3, 3)), "t": Array("float64", (3,)), "K": Array("float64", (3, 3)),
            "canonical_R": Array("float64", (3, 3)),
        }

    def dirname(self, config: ShapeNet1DConfig, preset: str) -> str:
        return pose_dirname(self.name, config, preset)

    def num_rows(self, config: ShapeNet1DConfig) -> int:
        return pose_rows(config)

    def plan(self, config: ShapeNet1DConfig) -> list[ShardSpec]:
        return pose_plan(config)

    def make_shard(self, config: ShapeNet1DConfig, spec: ShardSpec, rng: np.random.Generator
                   ) -> Iterator[Sample]:
        def angles(r: np.random.Generator) -> tuple[float, float]:
            return r.uniform(0.0, 2.0 * np.pi), 0.0

        for v, _ in turntable.orbit(spec.payload, config, rng, angles, base_elevation=ELEVATION):
            yield {"image": turntable.grey(v.frame.rgb), "azimuth": v.azimuth,
                   "category": v.category, "object": v.instance, "view": v.index,
                   "R": v.R, "t": v.t, "K": v.K, "canonical_R": v.canonical_R}

    def label_conventions(self, config: ShapeNet1DConfig) -> dict[str, dict]:
        return {"azimuth": {"range": [0.0, 2.0 * np.pi], "period": 2.0 * np.pi}}

    def caption(self, row: Sample) -> str:
        azimuth = np.degrees(row["azimuth"]) if "azimuth" in row else float("nan")
        return f"{row.get('category', '')} {row.get('object', '')} {azimuth:.0f}deg"

    def annotate(self, image: np.ndarray, row: Sample) -> np.ndarray:
        return draw_angle(image, row["azimuth"]) if "azimuth" in row else image
