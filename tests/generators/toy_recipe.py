"""A small recipe that only the tests register, to exercise the generation framework.

Each object is a flat coloured shape (disc, square, ring or cross; a bar is the unseen category)
seen from several in-plane rotations and positions: an RGB image, its depth map, its mask, a pose
and the shape's centre in pixels.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field

import cv2
import numpy as np

from generators.errors import UsageError
from generators.features import Array, FloatMap, Image, Value
from generators.recipe import FileSpec, Recipe, RecipeConfig, Sample, ShardSpec
from generators.splits import chunks, fraction_splits

CATEGORIES = ("disc", "square", "ring", "cross", "bar")


@dataclass(frozen=True)
class ToyConfig(RecipeConfig):
    train_categories: tuple[str, ...] = ("disc", "square", "ring", "cross")
    test_categories: tuple[str, ...] = ("bar",)
    objects_per_category: int = field(default=10, metadata={"help": "objects per category", "min": 1})
    images_per_object: int = field(default=6, metadata={"help": "views per object", "min": 1})
    image_size: int = field(default=32, metadata={"help": "image side in pixels", "min": 8})
    held_out: float = field(default=0.2, metadata={"help": "fraction of objects held out", "min": 0.0,
                                                   "below": 1.0})
    objects_per_shard: int = field(default=4, metadata={"help": "objects per shard", "min": 1})
    delay: float = field(default=0.0, metadata={"help": "seconds to sleep per sample", "min": 0.0,
                                                "max": 10.0})

    PRESETS = {"tiny": {"objects_per_category": 4, "images_per_object": 3, "held_out": 0.5},
               "small": {}, "paper": {"objects_per_category": 100, "images_per_object": 36}}

    def __post_init__(self) -> None:
        unknown = sorted(set(self.train_categories + self.test_categories) - set(CATEGORIES))
        if unknown:
            raise UsageError(f"unknown category {unknown[0]!r} (choose from: {', '.join(CATEGORIES)})")
        if not self.train_categories:
            raise UsageError("--train-categories must name at least one category")


def _object_colour(category: str, obj: int) -> tuple[int, int, int]:
    h = zlib.crc32(f"{category}/{obj}".encode())
    return (60 + h % 190, 60 + (h >> 8) % 190, 60 + (h >> 16) % 190)


def _draw(category: str, size: int, centre: np.ndarray, angle: float, radius: float) -> np.ndarray:
    mask = np.zeros((size, size), np.uint8)
    c = tuple(int(round(v)) for v in centre)
    r = max(2, int(round(radius)))
    if category == "disc":
        cv2.circle(mask, c, r, 1, -1)
    elif category == "ring":
        cv2.circle(mask, c, r, 1, max(1, r // 3))
    else:
        w = {"square": r, "cross": r, "bar": r}[category]
        h = {"square": r, "cross": max(1, r // 3), "bar": max(1, r // 4)}[category]
        for extra in ((0.0,) if category != "cross" else (0.0, 90.0)):
            box = cv2.boxPoints(((c[0], c[1]), (2 * w, 2 * h), np.degrees(angle) + extra))
            cv2.fillPoly(mask, [np.round(box).astype(np.int32)], 1)
    return mask


class Toy(Recipe):
    name = "toy"
    version = "1.0.0"
    description = "Coloured flat shapes with pose, depth and mask (test-only recipe)"
    Config = ToyConfig

    def features(self, config: ToyConfig):
        return {
            "image": Image(3), "mask": Image(1), "depth": FloatMap(("Y",)),
            "R": Array("float64", (3, 3)), "t": Array("float64", (3,)),
            "centre": Array("float64", (2,)), "category": Value("string"),
            "object": Value("int64"), "view": Value("int64"),
        }

    def num_rows(self, config: ToyConfig) -> int:
        categories = len(config.train_categories) + len(config.test_categories)
        return categories * config.objects_per_category * config.images_per_object

    def image_size(self, config: ToyConfig) -> tuple[int, int]:
        return config.image_size, config.image_size

    def plan(self, config: ToyConfig) -> list[ShardSpec]:
        splits = fraction_splits(config.train_categories, config.test_categories,
                                 config.objects_per_category, config.held_out)
        return [ShardSpec(split, len(group) * config.images_per_object, group)
                for split, objects in splits.items()
                for group in chunks(objects, config.objects_per_shard)]

    def make_shard(self, config: ToyConfig, spec: ShardSpec, rng: np.random.Generator) -> Iterator[Sample]:
        s = config.image_size
        for category, obj in spec.payload:
            colour = np.array(_object_colour(category, obj), np.uint8)
            for view in range(config.images_per_object):
                angle = rng.uniform(0, 2 * np.pi)
                centre = rng.uniform(0.3 * s, 0.7 * s, size=2)
                distance = rng.uniform(0.8, 1.2)
                mask = _draw(category, s, centre, angle, 0.18 * s / distance)
                image = np.full((s, s, 3), 20, np.uint8)
                image[mask > 0] = colour
                depth = np.where(mask > 0, distance, 0.0).astype(np.float32)
                cos, sin = np.cos(angle), np.sin(angle)
                R = np.array([[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]])
                t = np.array([*((centre - s / 2) * distance / s), distance])
                if config.delay:
                    time.sleep(config.delay)
                yield {"image": image, "mask": mask * 255, "depth": depth, "R": R, "t": t,
                       "centre": centre, "category": category, "object": obj, "view": view}

    def caption(self, row: Sample) -> str:
        return f"{row.get('category', '')} #{row.get('object', '')}"

    def annotate(self, image: np.ndarray, row: Sample) -> np.ndarray:
        if "centre" in row:
            x, y = (int(round(v)) for v in row["centre"])
            cv2.drawMarker(image, (x, y), (255, 0, 0), cv2.MARKER_CROSS, 6, 1)
        return image


class ToyWithFiles(Toy):
    """The toy recipe with a file beside its shards per object (its colour as text) and label
    conventions: what the framework does with `Recipe.files` and `Recipe.label_conventions`."""

    name = "toy-files"

    def files(self, config: ToyConfig) -> list[FileSpec]:
        splits = fraction_splits(config.train_categories, config.test_categories,
                                 config.objects_per_category, config.held_out)
        return [FileSpec(f"assets/colours/{c}-{i}.txt", (c, i)) for objs in splits.values() for c, i in objs]

    def make_file(self, config: ToyConfig, spec: FileSpec) -> bytes:
        return f"{_object_colour(*spec.payload)}\n".encode()

    def label_conventions(self, config: ToyConfig) -> dict[str, dict]:
        return {"centre": {"unit": "pixels", "range": [0, config.image_size]}}
