"""The recipe protocol: what a dataset module provides, and nothing about how it is run.

A recipe is a class with a frozen config dataclass (validated, with presets ``tiny``, ``small`` and
``paper``), ``features(config)`` (the columns), ``plan(config)`` (the shards, each with its split and
row count) and ``make_shard(config, spec, rng)`` (the samples of one shard, as dicts). Seeding,
writing, resuming and executing belong to `generators.framework`.

Optionally, ``files(config)`` and ``make_file(config, spec)`` give files the dataset holds beside
its shards (under ``assets/``, e.g. the meshes of its objects, which rows refer to by path), and
``label_conventions(config)`` what a consumer must know to read a label column (its range and
period, the axes of its frame); both go in the card.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, ClassVar, Self

import numpy as np

from generators.errors import UsageError
from generators.features import Feature

PRESETS = ("tiny", "small", "paper")
SPLITS = ("train", "val_ic", "test_ic", "test_cc")

Sample = dict[str, Any]


@dataclass(frozen=True)
class RecipeConfig:
    """Base of every recipe config. Subclasses add fields (their defaults are the `small` preset)
    and list per-preset overrides in ``PRESETS``; validation goes in ``__post_init__`` and raises
    `UsageError`, because every field is also a command-line flag."""

    PRESETS: ClassVar[dict[str, dict[str, Any]]] = {}

    @classmethod
    def preset(cls, name: str, **overrides: Any) -> Self:
        if name not in cls.PRESETS:
            raise UsageError(f"unknown preset {name!r} (choose from: {', '.join(cls.PRESETS)})")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise UsageError(f"{cls.__name__} has no field {unknown[0]!r}")
        return cls(**{**cls.PRESETS[name], **overrides})

    def to_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Self:
        hints = {f.name: f for f in dataclasses.fields(cls)}
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in data.items() if k in hints})


@dataclass(frozen=True)
class ShardSpec:
    """One shard: its split, how many samples it holds and what they are (``payload``, e.g. the
    (category, object) pairs in it). The framework fills in the numbering."""

    split: str
    num_rows: int
    payload: tuple = ()
    index: int = -1  # position in the plan: the spawn key of the shard's seed
    part: int = 0  # index within the split
    parts: int = 1  # number of shards in the split

    @property
    def filename(self) -> str:
        return f"data/{self.split}-{self.part:05d}-of-{self.parts:05d}.parquet"


@dataclass(frozen=True)
class FileSpec:
    """One file a dataset holds beside its shards: its path below the dataset root (under
    ``assets/``) and what it is made of (``payload``). Its bytes are a pure function of the recipe
    version, the config and the spec: no random stream."""

    name: str
    payload: tuple = ()


def number_shards(specs: list[ShardSpec]) -> list[ShardSpec]:
    """Give each spec its plan index and its position within its split."""
    totals: dict[str, int] = {}
    for spec in specs:
        totals[spec.split] = totals.get(spec.split, 0) + 1
    seen: dict[str, int] = {}
    numbered = []
    for i, spec in enumerate(specs):
        part = seen.get(spec.split, 0)
        seen[spec.split] = part + 1
        numbered.append(dataclasses.replace(spec, index=i, part=part, parts=totals[spec.split]))
    return numbered


class Recipe:
    """Base class of a dataset recipe; see the module docstring."""

    name: ClassVar[str]
    version: ClassVar[str]
    description: ClassVar[str]
    Config: ClassVar[type[RecipeConfig]]
    totals: ClassVar[tuple[str, ...]] = ()  # integer columns summed per split in the card (e.g. retries)

    def features(self, config: RecipeConfig) -> dict[str, Feature]:
        raise NotImplementedError

    def plan(self, config: RecipeConfig) -> list[ShardSpec]:
        raise NotImplementedError

    def make_shard(
        self, config: RecipeConfig, spec: ShardSpec, rng: np.random.Generator
    ) -> Iterator[Sample]:
        raise NotImplementedError

    def files(self, config: RecipeConfig) -> list[FileSpec]:
        """The files beside the shards; default: none."""
        return []

    def make_file(self, config: RecipeConfig, spec: FileSpec) -> bytes:
        raise NotImplementedError

    def label_conventions(self, config: RecipeConfig) -> dict[str, dict[str, Any]]:
        """Per label column, what reading it needs beyond its values (JSON-able), e.g.
        ``{"azimuth": {"range": [0, 6.28...], "period": 6.28...}}``; the card stores it as
        ``labels``. Default: nothing."""
        return {}

    def dirname(self, config: RecipeConfig, preset: str) -> str:
        """The default folder name under ``$MVSUITE_HOME/datasets``."""
        variant = getattr(config, "variant", None)
        return "-".join(str(p) for p in (self.name, variant, preset) if p)

    def caption(self, row: Sample) -> str:
        """A short label for a preview tile."""
        return str(row.get("category", ""))

    def annotate(self, image: np.ndarray, row: Sample) -> np.ndarray:
        """Draw the labels of ``row`` on a preview image (RGB uint8); default: nothing."""
        return image

    def info(self, dataset) -> list[str]:
        """Extra lines for ``mvgen info``, computed from the dataset's label columns (e.g. the
        positive rate per category of a grasp set); default: none."""
        return []


def shard_rng(seed: int, index: int) -> np.random.Generator:
    """The random stream of shard ``index``: independent of workers, executors and order."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
