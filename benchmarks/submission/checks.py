"""The refusals every submission format shares: each raises `UsageError` with a one-line reason."""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable
from pathlib import Path

from generators.errors import UsageError


def refuse(path: str | Path, reason: str) -> UsageError:
    return UsageError(f"{path}: {reason}")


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
