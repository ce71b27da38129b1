"""Result records: what one run of a method on a benchmark dataset with one seed produced.

A record is a typed, versioned JSON file that cites the dataset fingerprint, the resolved
hyperparameters, the code (method version, package versions, git commit) and the machine, so every
table cell can be traced to the data and code behind it. Reading is strict: a missing or unknown
field, or a value of the wrong type, is a :class:`RecordError` with a one-line reason.

Schema version 2, which new records are written with, declares besides the fields every record has:

- ``label``, the table row's name: the method and its variant, e.g. ``cnp (max, FCL) + DA``;
- ``curves`` (optional, like the three below: left out of the JSON when it holds nothing), metrics
  against a quantity: ``context_size``, the headline metric for each context size K, per test split;
  ``validation``, the headline on val_ic at each validation during training, against the step;
- ``clustering``, the clustering scores of the method's task representations (thesis Table 3.11);
- ``per_category``, the metrics per category of each test split (the 6D-pose Tables 4.3 and 4.4);
- ``eval_dataset``, the benchmark dataset (and its fingerprint) the test splits came from when it is
  not the training one (train on PBR-MCMS, test on Occlusion-MCMS: Table 4.6);
- ``submission``, on a record that `mvbench submit` wrote: the predictions file it re-scored
  (``file``, ``format``, ``sha256``). A record without it is self-reported (`mvbench run`'s own
  evaluation); the tables say which is which.

Version-1 records are read as well: they may hold any of these fields and may leave out ``label``.
A record keeps the version it was read with, so writing it back gives the same bytes.

Metric values may be NaN or infinite (a diverged run is still worth recording); they are written as
Python's ``NaN``/``Infinity`` JSON tokens and read back, and :func:`leaderboard.validate.validate`
rejects such records from the tables.
"""

from __future__ import annotations

import datetime
import json
import math
import re
from collections.abc import Callable, Iterable
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path
from typing import Any

from leaderboard.files import write_atomic

SCHEMA_VERSION = 2  # what new records are written with
READABLE_VERSIONS = (1, 2)
# left out of the JSON when empty
OPTIONAL = ("curves", "clustering", "per_category", "eval_dataset", "submission")
SPLITS = ("val_ic", "test_ic", "test_cc")  # the splits a record may hold metrics for
_SHA256 = re.compile(r"[0-9a-f]{64}")


class RecordError(ValueError):
    """A result record that cannot be read or does not follow the schema; the message is one line."""


@dataclass(frozen=True, kw_only=True)
class ResultRecord:
    """One run: a method, a benchmark dataset at a preset, one seed. Treat the dicts as read-only."""

    schema_version: int = SCHEMA_VERSION
    method: str
    method_version: str
    dataset: str  # benchmark dataset name, e.g. "distractor"
    recipe: str
    recipe_version: str
    variant: str | None
    preset: str
    fingerprint: str  # the dataset's sha256 fingerprint
    seed: int
    config: dict[str, Any]  # resolved method hyperparameters
    steps: int
    metrics: dict[str, dict[str, float]]  # split -> metric -> value
    headline: str
    metric_info: dict[str, dict[str, Any]]  # metric -> {"higher_is_better": bool, "label": str}
    train_seconds: float
    eval_seconds: float
    device: str
    hardware: str
    software: dict[str, str]  # package -> version
    git_commit: str | None
    date: str  # ISO 8601
    created_by: str
    label: str | None = None  # required from version 2 (see the module docstring)
    curves: dict[str, dict[str, Any]] = field(default_factory=dict)  # name -> {"metric", "x", "splits"}
    clustering: dict[str, Any] | None = None  # {"splits", "tasks", "categories", "scores"}
    per_category: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict)  # split.cat.metric
    eval_dataset: dict[str, str] | None = None  # {"dataset", "fingerprint"} of the test splits' dataset
    submission: dict[str, str] | None = None  # {"file", "format", "sha256"}: re-scored by mvbench submit

    def __post_init__(self) -> None:
        for f in fields(self):
            value = _CHECKS[f.name](f.name, getattr(self, f.name))
            object.__setattr__(self, f.name, value)  # normalised: floats, fresh dicts
        _check_version(self.schema_version)
        if self.label is None and "label" not in _optional(self.schema_version):
            raise _wrong("label", "a string (required from schema_version 2)", None)
        described = set(self.metric_info)
        if self.headline not in described:
            raise RecordError(f"headline {self.headline!r} has no entry in metric_info")
        for split, values in self.metrics.items():
            undescribed = sorted(set(values) - described)
            if undescribed:
                raise RecordError(f"metrics.{split}: {', '.join(undescribed)} not in metric_info")
        for name, curve in self.curves.items():
            if curve["metric"] not in described:
                raise RecordError(f"curves.{name}: metric {curve['metric']!r} not in metric_info")
        for split, categories in self.per_category.items():
            for category, values in categories.items():
                undescribed = sorted(set(values) - described)
                if undescribed:
                    raise RecordError(f"per_category.{split}.{category}: {', '.join(undescribed)} "
                                      "not in metric_info")
        if self.clustering is not None:
            undescribed = sorted(set(self.clustering["scores"]) - described)
            if undescribed:
                raise RecordError(f"clustering.scores: {', '.join(undescribed)} not in metric_info")

    @property
    def eval_draws(self) -> int:
        """How many draws of each test task its test scores average (``config.eval_draws``; a
        record without it was scored on one)."""
        return int(self.config.get("eval_draws", 1))

    def to_json(self) -> str:
        """The record as JSON: fields in schema order (optional ones only when they hold a value),
        nested keys sorted, newline at the end."""
        optional = _optional(self.schema_version)
        data = {f.name: _sort_keys(getattr(self, f.name)) for f in fields(self)
                if f.name not in optional or getattr(self, f.name) != _default(f)}
        return json.dumps(data, indent=2) + "\n"

    @classmethod
    def from_json(cls, text: str | bytes) -> ResultRecord:
        """Parse and check a record; raises :class:`RecordError` with a one-line reason."""
        try:
            data = json.loads(text)
        except (ValueError, UnicodeDecodeError) as exc:
            raise RecordError(f"not JSON: {exc}") from None
        if not isinstance(data, dict):
            raise RecordError(f"not a JSON object but {_kind(data)}")
        if "schema_version" not in data:
            raise RecordError("missing field: schema_version")
        version = data["schema_version"]
        _check_version(version)  # first: another version may have other fields
        names = [f.name for f in fields(cls)]
        missing = [n for n in names if n not in data and n not in _optional(version)]
        if missing:
            raise RecordError(f"missing field{'s' if len(missing) > 1 else ''}: {', '.join(missing)}")
        unknown = sorted(set(data) - set(names))
        if unknown:
            raise RecordError(f"unknown field{'s' if len(unknown) > 1 else ''}: {', '.join(unknown)}")
        return cls(**data)


def load_record(path: str | Path) -> ResultRecord:
    """Read one record file; raises :class:`RecordError` (the reason does not repeat the path)."""
    try:
        text = Path(path).read_bytes()
    except OSError as exc:
        raise RecordError(f"cannot read: {exc.strerror or exc}") from None
    return ResultRecord.from_json(text)


def load_records(paths: Iterable[str | Path]) -> list[tuple[str, ResultRecord | RecordError]]:
    """(path, record or the error reading it) for each path, in order; never raises RecordError.

    The result is what :func:`leaderboard.validate.validate` takes.
    """
    out: list[tuple[str, ResultRecord | RecordError]] = []
    for path in paths:
        try:
            out.append((str(path), load_record(path)))
        except RecordError as exc:
            out.append((str(path), exc))
    return out


def write_record(record: ResultRecord, path: str | Path) -> None:
    """Write a record atomically (temporary name in the same folder, then rename)."""
    write_atomic(path, record.to_json())


def _check_version(version: Any) -> None:
    if type(version) is not int or version not in READABLE_VERSIONS:
        raise RecordError(f"schema_version {version!r} is not supported "
                          f"(this mvsuite reads {', '.join(map(str, READABLE_VERSIONS))})")


def _optional(version: int) -> tuple[str, ...]:
    """The fields a record of this schema version may leave out."""
    return OPTIONAL + ("label",) if version == 1 else OPTIONAL


# --- field checks: each returns the normalised value or raises RecordError ---------------------------

def _kind(value: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean", int: "an integer",
            float: "a number", type(None): "null"}.get(type(value), type(value).__name__)


def _wrong(name: str, expected: str, value: Any) -> RecordError:
    return RecordError(f"field {name!r}: expected {expected}, got {_kind(value)}")


def _int(name: str, value: Any) -> int:
    if type(value) is not int:
        raise _wrong(name, "an integer", value)
    if value < 0 and name != "schema_version":
        raise RecordError(f"field {name!r}: must not be negative, got {value}")
    return value


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _wrong(name, "a number", value)
    return float(value)


def _seconds(name: str, value: Any) -> float:
    value = _number(name, value)
    if not math.isfinite(value) or value < 0:
        raise RecordError(f"field {name!r}: must be a finite number of seconds >= 0, got {value}")
    return value


def _str(name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise _wrong(name, "a string", value)
    return value


def _name(name: str, value: Any) -> str:
    if not _str(name, value).strip():
        raise RecordError(f"field {name!r}: must not be empty")
    return value


def _optional_str(name: str, value: Any) -> str | None:
    return None if value is None else _str(name, value)


def _fingerprint(name: str, value: Any) -> str:
    if not _SHA256.fullmatch(_str(name, value)):
        raise RecordError(f"field {name!r}: expected 64 lowercase hex characters (sha256), got {value!r}")
    return value


def _date(name: str, value: Any) -> str:
    try:
        datetime.datetime.fromisoformat(_str(name, value))
    except ValueError:
        raise RecordError(f"field {name!r}: not an ISO 8601 date: {value!r}") from None
    return value


def _object(name: str, value: Any) -> dict:
    if not isinstance(value, dict):
        raise _wrong(name, "an object", value)
    return value


def _config(name: str, value: Any) -> dict[str, Any]:
    # A JSON round trip copies the dict and makes it exactly what from_json(to_json()) gives back
    # (tuples become lists); keys must already be strings so that nothing is renamed on the way.
    _check_str_keys(name, _object(name, value))
    try:
        return json.loads(json.dumps(value))
    except (TypeError, ValueError) as exc:
        raise RecordError(f"field {name!r}: not JSON-serialisable: {exc}") from None


def _check_str_keys(where: str, value: Any) -> None:
    if isinstance(value, dict):
        for key, item in value.items():
            if not isinstance(key, str):
                raise RecordError(f"field {where!r}: key {key!r} is not a string")
            _check_str_keys(f"{where}.{key}", item)
    elif isinstance(value, list | tuple):
        for i, item in enumerate(value):
            _check_str_keys(f"{where}[{i}]", item)


def _metrics(name: str, value: Any) -> dict[str, dict[str, float]]:
    out = {}
    for split, values in _object(name, value).items():
        if split not in SPLITS:
            raise RecordError(f"field {name!r}: unknown split {split!r} "
                              f"(expected one of {', '.join(SPLITS)})")
        values = _object(f"{name}.{split}", values)
        out[split] = {_name(f"{name}.{split}", metric): _number(f"{name}.{split}.{metric}", v)
                      for metric, v in values.items()}
    return out


def _metric_info(name: str, value: Any) -> dict[str, dict[str, Any]]:
    out = {}
    for metric, info in _object(name, value).items():
        where = f"{name}.{metric}"
        _name(name, metric)
        info = _object(where, info)
        if set(info) != {"higher_is_better", "label"}:
            raise RecordError(f"field {where!r}: expected exactly the keys higher_is_better, label; "
                              f"got {', '.join(sorted(info)) or 'none'}")
        if not isinstance(info["higher_is_better"], bool):
            raise _wrong(f"{where}.higher_is_better", "a boolean", info["higher_is_better"])
        out[metric] = {"higher_is_better": info["higher_is_better"],
                       "label": _name(f"{where}.label", info["label"])}
    return out


def _software(name: str, value: Any) -> dict[str, str]:
    return {_str(name, k): _str(f"{name}.{k}", v) for k, v in _object(name, value).items()}


def _optional_name(name: str, value: Any) -> str | None:
    return None if value is None else _name(name, value)


def _keys(where: str, value: dict, expected: set[str]) -> None:
    if set(value) != expected:
        raise RecordError(f"field {where!r}: expected exactly the keys {', '.join(sorted(expected))}; "
                          f"got {', '.join(sorted(value)) or 'none'}")


def _split_name(where: str, value: Any) -> str:
    if value not in SPLITS:
        raise RecordError(f"field {where!r}: unknown split {value!r} (expected one of {', '.join(SPLITS)})")
    return value


def _list(where: str, value: Any) -> list:
    if not isinstance(value, list | tuple):
        raise _wrong(where, "a list", value)
    return list(value)


def _curves(name: str, value: Any) -> dict[str, dict[str, Any]]:
    out = {}
    for curve, spec in _object(name, value).items():
        where = f"{name}.{curve}"
        _name(name, curve)
        spec = _object(where, spec)
        _keys(where, spec, {"metric", "x", "splits"})
        x = [_int(f"{where}.x", v) for v in _list(f"{where}.x", spec["x"])]
        if not x or any(b <= a for a, b in zip(x, x[1:], strict=False)):
            raise RecordError(f"field {where + '.x'!r}: must be a non-empty, increasing list of integers")
        splits = {}
        for split, values in _object(f"{where}.splits", spec["splits"]).items():
            at = f"{where}.splits.{_split_name(f'{where}.splits', split)}"
            values = [_number(at, v) for v in _list(at, values)]
            if len(values) != len(x):
                raise RecordError(f"field {at!r}: {len(values)} values for {len(x)} points of x")
            splits[split] = values
        out[curve] = {"metric": _name(f"{where}.metric", spec["metric"]), "x": x, "splits": splits}
    return out


def _clustering(name: str, value: Any) -> dict[str, Any] | None:
    if value is None:
        return None
    value = _object(name, value)
    _keys(name, value, {"splits", "tasks", "categories", "scores"})
    splits = [_split_name(f"{name}.splits", _str(f"{name}.splits", s)) for s in _list(f"{name}.splits",
                                                                                     value["splits"])]
    scores = {_name(f"{name}.scores", k): _number(f"{name}.scores.{k}", v)
              for k, v in _object(f"{name}.scores", value["scores"]).items()}
    return {"splits": splits, "tasks": _int(f"{name}.tasks", value["tasks"]),
            "categories": _int(f"{name}.categories", value["categories"]), "scores": scores}


def _per_category(name: str, value: Any) -> dict[str, dict[str, dict[str, float]]]:
    out = {}
    for split, categories in _object(name, value).items():
        where = f"{name}.{_split_name(name, split)}"
        out[split] = {
            _name(where, c): {_name(f"{where}.{c}", m): _number(f"{where}.{c}.{m}", v)
                              for m, v in _object(f"{where}.{c}", values).items()}
            for c, values in _object(where, categories).items()}
    return out


def _eval_dataset(name: str, value: Any) -> dict[str, str] | None:
    if value is None:
        return None
    value = _object(name, value)
    _keys(name, value, {"dataset", "fingerprint"})
    return {"dataset": _name(f"{name}.dataset", value["dataset"]),
            "fingerprint": _fingerprint(f"{name}.fingerprint", value["fingerprint"])}


def _submission(name: str, value: Any) -> dict[str, str] | None:
    if value is None:
        return None
    value = _object(name, value)
    _keys(name, value, {"file", "format", "sha256"})
    return {"file": _name(f"{name}.file", value["file"]), "format": _name(f"{name}.format", value["format"]),
            "sha256": _fingerprint(f"{name}.sha256", value["sha256"])}


_CHECKS: dict[str, Callable[[str, Any], Any]] = {
    "schema_version": _int, "method": _name, "method_version": _name, "dataset": _name,
    "recipe": _name, "recipe_version": _name, "variant": _optional_str, "preset": _name,
    "fingerprint": _fingerprint, "seed": _int, "config": _config, "steps": _int, "metrics": _metrics,
    "headline": _name, "metric_info": _metric_info, "train_seconds": _seconds,
    "eval_seconds": _seconds, "device": _str, "hardware": _str, "software": _software,
    "git_commit": _optional_str, "date": _date, "created_by": _str,
    "label": _optional_name, "curves": _curves, "clustering": _clustering,
    "per_category": _per_category, "eval_dataset": _eval_dataset, "submission": _submission,
}


def _default(f) -> Any:
    return f.default_factory() if f.default_factory is not MISSING else f.default


def _sort_keys(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _sort_keys(value[k]) for k in sorted(value)}
    if isinstance(value, list):
        return [_sort_keys(v) for v in value]
    return value
