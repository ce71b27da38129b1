"""The example recipe of docs/extending.md: striped discs seen at random in-plane angles.

Each object is a disc of stripes with its own stripe frequency and colours; each of its images shows
it turned by a random angle in [0, pi), the label. A category is a stripe profile: three are seen in
training, the fourth only in `test_cc`.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from generators.errors import UsageError
from generators.features import Image, Value
from generators.recipe import Recipe, RecipeConfig, Sample, ShardSpec
from generators.splits import chunks, object_splits

# Stripe profiles over the phase u. Each is even in u, so a disc turned by pi looks the same, and
# the angle is a label in [0, pi).
PROFILES = {
    "cosine": lambda u: 0.5 + 0.5 * np.cos(u),
    "square": lambda u: (np.cos(u) > 0).astype(float),
    "lines": lambda u: (np.cos(u) > 0.8).astype(float),
    "beat": lambda u: 0.5 + 0.25 * (np.cos(u) + np.cos(3 * u)),
}


@dataclass(frozen=True)
class StripesConfig(RecipeConfig):
    train_categories: tuple[str, ...] = ("cosine", "square", "lines")
    test_categories: tuple[str, ...] = ("beat",)
    train_objects: int = field(default=16, metadata={"help": "train objects per training category"})
    val_objects: int = field(default=2, metadata={"help": "val_ic objects per training category"})
    test_objects: int = field(default=2, metadata={"help": "test_ic objects per training category"})
    test_cc_objects: int = field(default=20, metadata={"help": "test_cc objects per unseen category"})
    images_per_object: int = field(default=10, metadata={"help": "views per object"})
    image_size: int = field(default=64, metadata={"help": "image side in pixels"})
    objects_per_shard: int = field(default=10, metadata={"help": "objects per shard"})

    PRESETS = {"tiny": {"train_objects": 2, "val_objects": 1, "test_objects": 1, "test_cc_objects": 4,
                        "images_per_object": 4, "image_size": 32},
               "small": {},
               "paper": {"train_objects": 80, "val_objects": 10, "test_objects": 10,
                         "test_cc_objects": 100, "images_per_object": 30, "image_size": 128}}

    def __post_init__(self) -> None:
        unknown = sorted(set(self.train_categories + self.test_categories) - set(PROFILES))
        if unknown:
            raise UsageError(f"unknown category {unknown[0]!r} (choose from: {', '.join(PROFILES)})")
        if min(self.train_objects, self.images_per_object, self.objects_per_shard) < 1:
            raise UsageError("--train-objects, --images-per-object and --objects-per-shard "
                             "must be at least 1")
        if min(self.val_objects, self.test_objects, self.test_cc_objects) < 0:
            raise UsageError("--val-objects, --test-objects and --test-cc-objects must be at least 0")
        if self.image_size < 16:
            raise UsageError(f"--image-size must be at least 16, got {self.image_size}")


class Stripes(Recipe):
    name = "stripes"
    version = "1.0.0"
    description = "Striped discs at random in-plane angles (the example of docs/extending.md)"
    Config = StripesConfig

    def features(self, config: StripesConfig):
        return {"image": Image(3), "angle": Value("float64"), "category": Value("string"),
                "object": Value("int64")}

    def label_conventions(self, config: StripesConfig):
        return {"angle": {"range": [0.0, np.pi], "period": np.pi}}

    def plan(self, config: StripesConfig) -> list[ShardSpec]:
        counts = (config.train_objects, config.val_objects, config.test_objects)
        splits = object_splits(config.train_categories, config.test_categories, counts,
                               config.test_cc_objects)
        return [ShardSpec(split, len(group) * config.images_per_object, group)
                for split, objects in splits.items()
                for group in chunks(objects, config.objects_per_shard)]

    def make_shard(self, config: StripesConfig, spec: ShardSpec,
                   rng: np.random.Generator) -> Iterator[Sample]:
        s = config.image_size
        y, x = (np.mgrid[:s, :s] + 0.5 - s / 2) / (s / 2)  # pixel centres in [-1, 1], y down
        disc = (x**2 + y**2 <= 0.9**2)[..., None]
        for category, obj in spec.payload:
            # An object looks the same in every shard layout, so its looks come from its name;
            # `rng` (the shard's stream) draws only the views.
            looks = np.random.default_rng(zlib.crc32(f"{category}/{obj}".encode()))
            frequency = looks.uniform(1.0, 3.0)  # stripes per disc radius
            ink, paper = looks.integers(0, 256, size=(2, 3))
            for _ in range(config.images_per_object):
                angle = rng.uniform(0, np.pi)
                u = 2 * np.pi * frequency * (x * np.cos(angle) + y * np.sin(angle))
                shade = PROFILES[category](u)[..., None]
                image = np.where(disc, paper + (ink - paper) * shade, 40.0)
                yield {"image": image.round().astype(np.uint8), "angle": angle,
                       "category": category, "object": obj}
