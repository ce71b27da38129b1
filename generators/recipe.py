"""The recipe protocol: what a dataset module provides, and nothing about how it is run.

A recipe is a class with a frozen config dataclass (validated, with presets ``tiny``, ``small`` and
``paper``), ``features(config)`` (the columns), ``plan(config)`` (the shards, each with its split and
row count) and ``make_shard(config, spec, rng)`` (the samples of one shard, as dicts). Seeding,
writing, resuming and executing belong to `generators.framework`.

Optionally, ``files(config)`` and ``make_file(config, spec)`` give files the dataset holds beside
its shards (under ``assets/``, e.g. the meshes of its objects, which rows refer to by path), and
``label_conventions(config)`` what a consumer must know to read a label column (its range and
period, the axes of its frame); both go in the card.

Every config field is range-checked before the recipe's own ``__post_init__`` runs
(`check_fields`): its type, a finite value for a float, and the bounds its metadata declares
(``min`` / ``max`` inclusive, ``above`` / ``below`` exclusive, ``length`` of a tuple); an int
without ``min`` must be non-negative, and every int fits in 64 bits. `Recipe.estimate` gives a
dataset's rows and bytes from its config alone, so that the framework can refuse one that cannot
fit before it plans or writes anything.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, Self

import numpy as np

from generators.errors import UsageError
from generators.features import Array, Feature, FloatMap, Image, Value

PRESETS = ("tiny", "small", "paper")
SPLITS = ("train", "val_ic", "test_ic", "test_cc")

Sample = dict[str, Any]
INT64_MAX = 2**63 - 1
# Bytes per raw byte of an encoded image, as measured on the tiny and small presets (rendered
# objects on flat or blurred backgrounds): PNG about 1/6 of the pixels' bytes, ZIP EXR about 1/3.
PNG_RATIO, EXR_RATIO = 6, 3


def flag(name: str) -> str:
    """The command-line flag of a config field: ``num_objects`` -> ``--num-objects``."""
    return "--" + name.replace("_", "-")


def unwrap_optional(tp: Any) -> tuple[Any, bool]:
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return tp, False


def bounds_text(meta: typing.Mapping[str, Any]) -> str:
    """The bounds a field's metadata declares, as text: ``in [0, 1)``, ``>= 1``, ``> 0``."""
    lo = f"[{meta['min']:g}" if "min" in meta else f"({meta['above']:g}" if "above" in meta else None
    hi = f"{meta['max']:g}]" if "max" in meta else f"{meta['below']:g})" if "below" in meta else None
    if lo and hi:
        return f"in {lo}, {hi}"
    if lo:
        return f"{'>=' if lo[0] == '[' else '>'} {lo[1:]}"
    return f"{'<=' if hi[-1] == ']' else '<'} {hi[:-1]}"


def _check_number(name: str, value: Any, tp: type, meta: typing.Mapping[str, Any]) -> None:
    if tp is int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise UsageError(f"{flag(name)} takes integers, got {value!r}")
        low, high = meta.get("min", 0), meta.get("max", INT64_MAX)
        if not low <= value <= high:
            if "max" in meta:
                raise UsageError(f"{flag(name)} must be in [{low}, {high}], got {value}")
            if value > high:
                raise UsageError(f"{flag(name)} must fit in 64 bits (at most {high}), got {value}")
            bound = "non-negative" if low == 0 else f"at least {low}"
            raise UsageError(f"{flag(name)} must be {bound}, got {value}")
        return
    if not isinstance(value, int | float) or isinstance(value, bool):
        raise UsageError(f"{flag(name)} takes numbers, got {value!r}")
    if not math.isfinite(value):
        raise UsageError(f"{flag(name)} must be a finite number, got {value}")
    if (("min" in meta and value < meta["min"]) or ("max" in meta and value > meta["max"])
            or ("above" in meta and value <= meta["above"]) or ("below" in meta and value >= meta["below"])):
        raise UsageError(f"{flag(name)} must be {bounds_text(meta)}, got {value:g}")


def _check_value(name: str, tp: Any, value: Any, meta: typing.Mapping[str, Any]) -> None:
    tp, optional = unwrap_optional(tp)
    if value is None and optional:
        return
    origin = typing.get_origin(tp)
    if origin is Literal:
        choices = typing.get_args(tp)
        if not any(value == c and type(value) is type(c) for c in choices):
            raise UsageError(f"unknown {flag(name)} {value!r} (choose from: {', '.join(map(str, choices))})")
    elif origin is tuple:
        if not isinstance(value, tuple):
            raise UsageError(f"{flag(name)} takes a tuple of values, got {value!r}")
        if "length" in meta and len(value) != meta["length"]:
            raise UsageError(f"{flag(name)} takes {meta['length']} values, got {len(value)}")
        item = typing.get_args(tp)[0]
        for v in value:
            _check_value(name, item, v, meta)
        repeated = [v for i, v in enumerate(value) if v in value[:i]]
        if item is str and repeated:
            raise UsageError(f"{flag(name)} names {repeated[0]!r} twice")
    elif tp is bool:
        if not isinstance(value, bool):
            raise UsageError(f"{flag(name)} is true or false, got {value!r}")
    elif tp is str:
        if not isinstance(value, str) or not value or "\0" in value:
            raise UsageError(f"{flag(name)} takes a non-empty string, got {value!r}")
    elif tp in (int, float):
        _check_number(name, value, tp, meta)
    else:
        raise TypeError(f"{name}: no check for type {tp!r}")


def check_fields(config: RecipeConfig) -> None:
    """The checks every config field gets (see the module docstring); a `UsageError` naming the
    flag of the first field that fails."""
    hints = typing.get_type_hints(type(config))
    for f in dataclasses.fields(config):
        _check_value(f.name, hints[f.name], getattr(config, f.name), f.metadata)


@dataclass(frozen=True)
class RecipeConfig:
    """Base of every recipe config. Subclasses add fields (their defaults are the `small` preset)
    and list per-preset overrides in ``PRESETS``; validation goes in ``__post_init__`` and raises
    `UsageError`, because every field is also a command-line flag."""

    PRESETS: ClassVar[dict[str, dict[str, Any]]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """A subclass's own ``__post_init__`` runs after `check_fields`, so no field goes unchecked."""
        super().__init_subclass__(**kwargs)
        own = cls.__dict__.get("__post_init__")
        if own is None or getattr(own, "checks_fields", False):
            return

        @functools.wraps(own)
        def __post_init__(self) -> None:
            check_fields(self)
            own(self)

        __post_init__.checks_fields = True  # type: ignore[attr-defined]
        cls.__post_init__ = __post_init__  # type: ignore[method-assign]

    def __post_init__(self) -> None:
        check_fields(self)

    __post_init__.checks_fields = True  # type: ignore[attr-defined]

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


@dataclass(frozen=True)
class SizeEstimate:
    """How big a dataset of some config would be, known before it is planned: its rows, its bytes
    on disk (about) and the size of its images (width, height; 0 x 0 without images)."""

    rows: int
    bytes: int
    image_size: tuple[int, int] = (0, 0)


def row_bytes(features: dict[str, Feature], image_size: tuple[int, int]) -> int:
    """About how many bytes a row of ``features`` takes in a shard, its images and maps being
    ``image_size``: encoded media by `PNG_RATIO` and `EXR_RATIO`, numbers as stored."""
    pixels = image_size[0] * image_size[1]
    total = 0.0
    for f in features.values():
        if isinstance(f, Image):
            total += pixels * f.channels * np.dtype(f.dtype).itemsize / PNG_RATIO
        elif isinstance(f, FloatMap):
            total += pixels * len(f.channels) * 4 / EXR_RATIO
        elif isinstance(f, Array):
            total += f.size * (16 if f.dtype == "string" else np.dtype(f.dtype).itemsize)
        elif isinstance(f, Value):
            total += 16 if f.dtype == "string" else 8
    return math.ceil(total)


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

    def num_rows(self, config: RecipeConfig) -> int:
        """The rows the plan holds, without making the plan (which for a config of absurd size
        would not fit in memory). Default: from the plan; a recipe whose counts are flags gives
        the closed form."""
        return sum(spec.num_rows for spec in self.plan(config))

    def image_size(self, config: RecipeConfig) -> tuple[int, int]:
        """(width, height) of the images and maps of a row. Default: the config's ``width`` and
        ``height``, or its ``size`` (square), else no images (0, 0)."""
        if hasattr(config, "width") and hasattr(config, "height"):
            return int(config.width), int(config.height)
        if hasattr(config, "size"):
            return int(config.size), int(config.size)
        return 0, 0

    def estimate(self, config: RecipeConfig) -> SizeEstimate:
        """Rows, bytes and image size of the dataset, from the config alone: `num_rows` times
        `row_bytes` of the features at `image_size`. A recipe with files beside its shards adds
        theirs."""
        size = self.image_size(config)
        rows = self.num_rows(config)
        return SizeEstimate(rows, rows * row_bytes(self.features(config), size), size)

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
