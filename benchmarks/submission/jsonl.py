"""The JSON Lines submission files (regression labels, grasp scores): header, lines and their ids.

Line 1 is the header `header` writes, every other line one target of one fixed evaluation episode,
a JSON object with exactly the format's fields: ``split`` (a string), ``draw``, ``sample`` and
``target`` (integers: the id), ``context`` (the rows the prediction was made from) and the value.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from benchmarks.registry import BenchmarkDataset
from benchmarks.submission.checks import FORMAT, check_header, check_ids, refuse
from benchmarks.task import TEST_SPLITS
from generators.dataset import Dataset

ID = ("split", "draw", "sample", "target")
Episode = tuple[int, int, int, list[int]]  # (draw, sample, target, context rows) of one scored target


def entries(predictions: dict[str, Any], episodes_of: Callable[[str], list[Episode]], field: str,
            encode: Callable[[Any], Any]) -> list[dict[str, Any]]:
    """The lines of a run's test predictions (split -> one per episode target, in scoring order),
    each split's episodes from ``episodes_of``, the value under ``field`` as ``encode`` writes it."""
    out = []
    for split in TEST_SPLITS:
        if split in predictions:
            for (draw, sample, j, context), value in zip(episodes_of(split), predictions[split], strict=True):
                out.append({"split": split, "draw": draw, "sample": sample, "target": j, "context": context,
                            field: encode(value)})
    return out


def pinned_entries(path: Path, rows: list[dict[str, Any]], episodes: dict[str, list[Episode]]
                   ) -> dict[str, list[tuple[dict[str, Any], str]]]:
    """Each split's entries in the pinned episodes' order, with each one's place in words: refused
    unless the ids are exactly the episodes' (none missing, duplicate or unknown) and each entry
    was predicted from its episode's contexts."""
    ids = ((s, draw, sample, j) for s, eps in episodes.items() for draw, sample, j, _ in eps)
    check_ids(path, map(key, rows), ids, "(split, draw, sample, target)")
    by_key = {key(r): r for r in rows}
    out = {}
    for s, eps in episodes.items():
        found = [by_key[(s, draw, sample, j)] for draw, sample, j, _ in eps]
        out[s] = [(e, check_context(path, e, eps[i][3])) for i, e in enumerate(found)]
    return out


def header(kind: str, bench: BenchmarkDataset, dataset: Dataset) -> dict[str, Any]:
    return {"format": FORMAT, "version": 1, "kind": kind, "dataset": bench.name,
            "preset": dataset.card.preset, "fingerprint": dataset.card.fingerprint}


def write_lines(head: dict[str, Any], entries: Sequence[dict[str, Any]]) -> str:
    return "\n".join(json.dumps(e) for e in (head, *entries)) + "\n"


def read(path: Path, kind: str, fields: tuple[str, ...], bench: BenchmarkDataset, dataset: Dataset,
         fingerprint: str | None) -> list[dict[str, Any]]:
    """Every entry after a header that names ``kind`` and the pinned data, each with its ``line``."""
    lines = _lines(path)
    check_header(path, "line 1", _json(path, 1, lines[0]), kind, bench, dataset, fingerprint)
    return [_entry(path, n, line, fields) for n, line in enumerate(lines[1:], start=2)]


def key(entry: dict[str, Any]) -> tuple:
    return tuple(entry[k] for k in ID)


def check_context(path: Path, entry: dict[str, Any], context: list[int]) -> str:
    """The entry's place in one line's words; refused unless predicted from the pinned contexts."""
    split, draw, sample, target = key(entry)
    where = f"line {entry['line']} ({split}, draw {draw}, sample {sample}, target {target})"
    if entry["context"] != context:
        raise refuse(path, f"{where}: predicted from contexts {entry['context']}, the pinned episode's are "
                           f"{context}")
    return where


def _lines(path: Path) -> list[str]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise refuse(path, "not a JSON Lines file (not UTF-8 text)") from None
    lines = [line for line in text.splitlines() if line.strip()]
    if not lines:
        raise refuse(path, "empty: expected a header line and one line per prediction")
    return lines


def _json(path: Path, n: int, line: str) -> Any:
    try:
        return json.loads(line)
    except ValueError:
        raise refuse(path, f"line {n} is not JSON (expected JSON Lines: docs/submit.md)") from None


def _entry(path: Path, n: int, line: str, fields: tuple[str, ...]) -> dict[str, Any]:
    entry = _json(path, n, line)
    if not isinstance(entry, dict) or set(entry) != set(fields):
        raise refuse(path, f"line {n}: expected exactly the keys {', '.join(fields)}")
    for name in ID[1:]:
        if isinstance(entry[name], bool) or not isinstance(entry[name], int):
            raise refuse(path, f"line {n}: {name} must be an integer, got {entry[name]!r}")
    if not isinstance(entry["split"], str):
        raise refuse(path, f"line {n}: split must be a string, got {entry['split']!r}")
    if not isinstance(entry["context"], list):
        raise refuse(path, f"line {n}: context must be a list of rows")
    return {**entry, "line": n}
