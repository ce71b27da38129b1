"""Where an instance's randomness comes from: its (seed, category, instance), nothing global."""

from __future__ import annotations

import zlib

import numpy as np

# Independent streams of one instance (the third spawn-key entry; 0 is left out so that the
# build stream is exactly SeedSequence(seed, spawn_key=(category_id, instance))).
KEYPOINT_STREAM = 1


def category_id(name: str) -> int:
    """A stable 32-bit id of a category name (CRC-32), independent of registration order."""
    return zlib.crc32(name.encode("utf-8"))


def instance_rng(category: str, instance: int, seed: int, stream: int | None = None) -> np.random.Generator:
    """The generator of one instance; ``stream`` selects an independent side stream."""
    key = (category_id(category), instance) + (() if stream is None else (stream,))
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))
