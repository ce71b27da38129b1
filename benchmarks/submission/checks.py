"""The refusals every submission format shares: each raises `UsageError` with a one-line reason."""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from generators.errors import UsageError

if TYPE_CHECKING:
    from benchmarks.registry import BenchmarkDataset
    from generators.dataset import Dataset

FORMAT = "mvsuite-predictions"  # the header's (or Parquet metadata's) "format" of the mvsuite files


def refuse(path: str | Path, reason: str) -> UsageError:
    return UsageError(f"{path}: {reason}")


def check_header(path: str | Path, where: str, head: Any, kind: str, bench: BenchmarkDataset,
                 dataset: Dataset, fingerprint: str | None) -> None:
    """A header (``format``, ``version``, ``kind``, ``dataset``, ``preset``, ``fingerprint``) of the
    ``kind``'s format that names ``bench`` and the pinned data (and ``--fingerprint``, if given)."""
    if not isinstance(head, dict) or head.get("format") != FORMAT or head.get("kind") != kind:
        raise refuse(path, f"{where} is not a {FORMAT} header for {kind} (docs/submit.md)")
    if head.get("version") != 1:
        raise refuse(path, f"format version {head.get('version')!r} is not supported (this mvsuite reads 1)")
    if head.get("dataset") != bench.name:
        raise refuse(path, f"predictions for dataset {head.get('dataset')!r}, not {bench.name!r}")
    declared = str(head.get("fingerprint"))
    if declared != dataset.card.fingerprint or (fingerprint and not declared.startswith(fingerprint)):
        raise other_data(path, declared, bench, dataset)


def other_data(path: str | Path, declared: str, bench: BenchmarkDataset, dataset: Dataset) -> UsageError:
    return refuse(path, f"predictions on data with fingerprint {declared[:12]}, not the pinned "
                        f"{dataset.card.fingerprint[:12]} of {bench.name}/{dataset.card.preset}")


def finite_numbers(path: str | Path, where: str, values: object, size: int) -> list[float]:
    """``values`` as ``size`` finite floats (a JSON list, or a list of strings from a CSV cell)."""
    if not isinstance(values, list) or len(values) != size:
        got = f"{len(values)} values" if isinstance(values, list) else type(values).__name__
        raise refuse(path, f"{where}: expected {size} numbers, got {got}")
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int | float | str):
            raise refuse(path, f"{where}: {v!r} is not a number")
        try:
            number = float(v)
        except ValueError:
            raise refuse(path, f"{where}: {v!r} is not a number") from None
        if not math.isfinite(number):
            raise refuse(path, f"{where}: non-finite value {v}")
        out.append(number)
    return out


def check_ids(path: str | Path, given: Iterable[Hashable], expected: Iterable[Hashable], name: str) -> None:
    """Every expected id once, and nothing else (``given`` in file order, duplicates included)."""
    expected = set(expected)
    seen: set[Hashable] = set()
    for key in given:
        if key in seen:
            raise refuse(path, f"duplicate {name} {_text(key)}")
        if key not in expected:
            raise refuse(path, f"{name} {_text(key)} is not one of the pinned test split's")
        seen.add(key)
    missing = expected - seen
    if missing:
        first = min(missing)
        raise refuse(path, f"{len(missing)} {name}s of the pinned test splits missing "
                           f"(first: {_text(first)})")


def _text(key: Hashable) -> str:
    return "(" + ", ".join(map(str, key)) + ")" if isinstance(key, tuple) else str(key)
