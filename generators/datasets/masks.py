"""What the object-discovery recipes (clevr, dsprites, chairs) share: a base, masks, object columns,
visibility.

Every image of these datasets is stored with:

- ``mask``: one uint8 label map (an `Image(1)` PNG, lossless). 0 is the background (floor,
  backdrop), the first entity as in the multi-object literature; k = 1 .. ``num_objects`` is
  object k, whose attributes are entry k - 1 of each per-object array. It is what
  `benchmarks.metrics.clustering` takes as integer labels, (B, H, W) with the background 0; the
  binary mask of object k is ``mask == k`` and the (K, H, W) one-hot stack is
  ``np.moveaxis(np.eye(max_objects + 1, dtype=bool)[mask], -1, 0)``. Every object keeps at least
  the recipe's minimum of visible pixels, so all of 0 .. num_objects occur (0 almost always).
- ``num_objects``: the object count.
- Per-object attributes: fixed-size arrays of length ``max_objects`` (the recipe's), entries past
  ``num_objects`` padded with -1 (integer codes) or NaN (floats). Categorical attributes (shape,
  colour, material) are integer codes into the vocabularies the recipe's module lists.
- ``scene``: the scene's index in its split; ``category``: always "scene". Object discovery has no
  categories: the column keeps `mvgen info` and shard verification working.

Splits: ``train``, ``val_ic`` (held-out scenes for model selection) and ``test_ic`` (held-out
scenes for the scores), all drawn alike; the sizes are counted in scenes (an image each, or
``views`` images of a chairs scene). `DiscoveryConfig` and `DiscoveryRecipe` are the base of the
recipes: the split sizes and their checks, the plan, the per-scene streams and the common columns;
a recipe adds its scene's columns and rows.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from generators.errors import UsageError
from generators.features import Array, Feature, Image, Value
from generators.recipe import Recipe, RecipeConfig, Sample, ShardSpec

if TYPE_CHECKING:  # dsprites needs no scene: keep trimesh out of its workers
    from generators.scene import Camera, Frame, Scene

CATEGORY = "scene"
SPLITS = ("train", "val_ic", "test_ic")
INT_PAD, FLOAT_PAD = -1, np.nan

# Preview colours of labels 1, 2, ... (Tableau 10, then repeating); the background stays black.
_TAB10 = np.array([[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189],
                   [140, 86, 75], [227, 119, 194], [127, 127, 127], [188, 189, 34], [23, 190, 207]], np.uint8)
PALETTE = np.vstack([np.zeros((1, 3), np.uint8), np.resize(_TAB10, (255, 3))])


@dataclass(frozen=True)
class DiscoveryConfig(RecipeConfig):
    """Base of the discovery configs: ``SIZES`` names the fields holding the scenes of train, val_ic
    and test_ic, ``PER_SHARD`` the scenes per shard; subclasses call `check_sizes`."""

    SIZES: ClassVar[tuple[str, str, str]] = ("train_images", "val_images", "eval_images")
    PER_SHARD: ClassVar[str] = "images_per_shard"

    def split_sizes(self) -> dict[str, int]:
        """Scenes per split, the empty ones left out."""
        sizes = {split: getattr(self, name) for split, name in zip(SPLITS, self.SIZES, strict=True)}
        return {split: n for split, n in sizes.items() if n}

    def check_sizes(self) -> None:
        if not any(getattr(self, name) for name in self.SIZES):
            flags = ", ".join(f"--{name.replace('_', '-')}" for name in self.SIZES)
            raise UsageError(f"{flags} must not all be 0")


class DiscoveryRecipe(Recipe):
    """Base of the discovery recipes. Subclasses give `scene_columns` (their columns past
    `columns`) and `scene_rows` (the rows of one scene, from its own stream, without ``scene`` and
    ``category``), ``image_side`` (their square images' side in pixels), and ``rows_per_scene``
    where a scene has several images."""

    image_side: ClassVar[int]

    def scene_columns(self, config: DiscoveryConfig) -> dict[str, Feature]:
        raise NotImplementedError

    def scene_rows(self, config: DiscoveryConfig, rng: np.random.Generator) -> Iterator[Sample]:
        raise NotImplementedError

    def rows_per_scene(self, config: DiscoveryConfig) -> int:
        return 1

    def features(self, config: DiscoveryConfig) -> dict[str, Feature]:
        return {**columns(), **self.scene_columns(config)}

    def num_rows(self, config: DiscoveryConfig) -> int:
        return sum(config.split_sizes().values()) * self.rows_per_scene(config)

    def image_size(self, config: DiscoveryConfig) -> tuple[int, int]:
        return self.image_side, self.image_side

    def plan(self, config: DiscoveryConfig) -> list[ShardSpec]:
        per_shard = getattr(config, config.PER_SHARD)
        return plan_scenes(config.split_sizes(), per_shard, self.rows_per_scene(config))

    def make_shard(self, config: DiscoveryConfig, spec: ShardSpec, rng: np.random.Generator
                   ) -> Iterator[Sample]:
        first, count = spec.payload
        for index, scene_rng in enumerate(rng.spawn(count), start=first):
            for row in self.scene_rows(config, scene_rng):
                yield {**row, "scene": index, "category": CATEGORY}

    def caption(self, row: Sample) -> str:
        return caption(row)

    def annotate(self, image: np.ndarray, row: Sample) -> np.ndarray:
        return beside_masks(image, row)


def columns() -> dict[str, Feature]:
    """The image, its label map and the counts; recipes add their attribute arrays."""
    return {"image": Image(3), "mask": Image(1), "num_objects": Value("int64"),
            "scene": Value("int64"), "category": Value("string")}


def camera_columns() -> dict[str, Feature]:
    """Intrinsics and the world-to-camera pose (OpenCV axes) of the image's camera."""
    return {"K": Array("float64", (3, 3)), "camera_R": Array("float64", (3, 3)),
            "camera_t": Array("float64", (3,))}


def camera_values(cam: Camera) -> Sample:
    return {"K": cam.K.copy(), "camera_R": cam.world_to_camera[:3, :3].copy(),
            "camera_t": cam.world_to_camera[:3, 3].copy()}


def plan_scenes(counts: dict[str, int], scenes_per_shard: int, rows_per_scene: int = 1) -> list[ShardSpec]:
    """Shards of consecutive scenes per split; a shard's payload is (first scene, scene count)."""
    specs = []
    for split, scenes in counts.items():
        for first in range(0, scenes, scenes_per_shard):
            count = min(scenes_per_shard, scenes - first)
            specs.append(ShardSpec(split, count * rows_per_scene, (first, count)))
    return specs


def padded(values: Sequence | np.ndarray, length: int, fill: float = FLOAT_PAD, dtype: str = "float64"
           ) -> np.ndarray:
    """``values`` (n, ...) as an array of ``length`` rows, the rows past n set to ``fill``."""
    values = np.asarray(values, dtype=dtype)
    out = np.full((length, *values.shape[1:]), fill, dtype=dtype)
    out[:len(values)] = values
    return out


def codes(names: Sequence[str], vocabulary: Sequence[str], length: int) -> np.ndarray:
    """Integer codes of ``names`` in ``vocabulary``, padded with -1 to ``length``."""
    return padded([vocabulary.index(n) for n in names], length, INT_PAD, "int32")


def label_map(instance: np.ndarray, count: int) -> np.ndarray:
    """The uint8 label map of a renderer's instance ids, objects having ids 1 .. ``count``."""
    if count > 255 or instance.max(initial=0) > count:
        raise ValueError(f"instance ids up to {instance.max()} for {count} objects")
    return instance.astype(np.uint8)


def pixel_counts(labels: np.ndarray, count: int) -> np.ndarray:
    """(count,) visible pixels of objects 1 .. ``count`` in a label or instance map."""
    return np.bincount(labels.ravel(), minlength=count + 1)[1:count + 1]


def until_visible(scene: Scene, cameras: Sequence[Camera], count: int, min_pixels: int,
                  move: Callable[[list[int]], None], rounds: int) -> list[Frame] | None:
    """Raster frames, with instance maps, of ``scene`` seen from each camera, once each of its
    objects 1 .. ``count`` (instance ids) has at least ``min_pixels`` visible pixels in every view.

    Objects under the minimum are re-placed by ``move(indices)`` (0-based: object i has instance
    id i + 1) and the views are rendered again, at most ``rounds`` times; None if that does not
    get there. The raster backend only: it is what visibility checks use, before any Cycles render.
    """
    from generators.render.raster import render

    for _ in range(rounds):
        frames = []
        for cam in cameras:
            scene.camera = cam
            frames.append(render(scene))
        visible = np.min([pixel_counts(f.instance, count) for f in frames], axis=0)
        under = np.flatnonzero(visible < min_pixels).tolist()
        if not under:
            return frames
        move(under)
    return None


def caption(row: Sample) -> str:
    if "num_objects" not in row:
        return str(row.get("category", ""))
    return f"#{row.get('scene', '')} n={row['num_objects']}"


def beside_masks(image: np.ndarray, row: Sample) -> np.ndarray:
    """The image and, to its right, its label map colour-coded over a dimmed copy of it."""
    if "mask" not in row:
        return image
    labels = np.asarray(row["mask"])
    colours = PALETTE[labels].astype(np.float32)
    dimmed = image.astype(np.float32) * 0.35
    coded = np.where(labels[..., None] > 0, 0.75 * colours + 0.25 * image, dimmed)
    return np.concatenate([image, np.clip(coded + 0.5, 0, 255).astype(np.uint8)], axis=1)
