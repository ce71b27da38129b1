"""Image-regression predictions as JSON Lines, keyed by the shards' sample ids.

Line 1 is a header, ``{"format": "mvsuite-predictions", "version": 1, "kind": "regression",
"dataset": ..., "preset": ..., "fingerprint": ...}``; every other line one target of one fixed
evaluation episode (`benchmarks.regression.episodes.eval_rows`):

    {"split": "test_ic", "draw": 0, "sample": 17, "target": 2, "context": [3, 9], "prediction": [0.1, 0.7]}

``sample`` is the row of the split (`Dataset.get(split, sample)`), ``target`` its place among the
episode's targets (a small task repeats a sample), ``context`` the rows the prediction was made from
(checked: a prediction from other contexts is refused), ``prediction`` the label (D numbers, the
label column's units). The values are scored as float32, as the runner's predictions are.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.registry import BenchmarkDataset
from benchmarks.regression.episodes import eval_rows
from benchmarks.regression.task import score
from benchmarks.submission import Scored
from benchmarks.submission.checks import check_ids, finite_numbers, refuse
from benchmarks.task import TEST_SPLITS
from benchmarks.task_index import TaskIndex
from generators.dataset import Dataset
from leaderboard.files import write_atomic

FORMAT = "mvsuite-predictions"
FIELDS = ("split", "draw", "sample", "target", "context", "prediction")


def episodes(index: TaskIndex, bench: BenchmarkDataset) -> list[tuple[int, int, int, list[int]]]:
    """(draw, sample, target, context rows) of every scored target of a test split, in scoring order."""
    k = index.max_context(bench.eval_context)
    out = []
    for draw, _, rows in eval_rows(index, k, bench.targets, bench.eval_draws):
        context = [int(r) for r in rows[:k]]
        out += [(draw, int(sample), j, context) for j, sample in enumerate(rows[k:])]
    return out


def header(bench: BenchmarkDataset, dataset: Dataset) -> dict[str, Any]:
    return {"format": FORMAT, "version": 1, "kind": "regression", "dataset": bench.name,
            "preset": dataset.card.preset, "fingerprint": dataset.card.fingerprint}


class RegressionPredictions:
    name: ClassVar[str] = "mvsuite-predictions-jsonl"
    suffix: ClassVar[str] = ".jsonl"

    @staticmethod
    def write(task: Any, dataset: Dataset, path: Path) -> None:
        lines = [json.dumps(header(task.bench, dataset))]
        for split in TEST_SPLITS:
            if split not in task.predictions:
                continue
            preds = task.predictions[split]
            for (draw, sample, j, context), pred in zip(episodes(task.indexes[split], task.bench), preds,
                                                        strict=True):
                lines.append(json.dumps({"split": split, "draw": draw, "sample": sample, "target": j,
                                         "context": context, "prediction": [float(v) for v in pred]}))
        write_atomic(path, "\n".join(lines) + "\n")

    @staticmethod
    def score(path: Path, bench: BenchmarkDataset, dataset: Dataset, fingerprint: str | None) -> Scored:
        lines = _read_lines(path)
        _check_header(path, lines[0], bench, dataset, fingerprint)
        splits = [s for s in TEST_SPLITS if s in dataset.splits]
        indexes = {s: TaskIndex(dataset, s, bench.inputs, bench.label, bench.task_key) for s in splits}
        pinned = {s: episodes(indexes[s], bench) for s in splits}
        rows = [_entry(path, n, line) for n, line in enumerate(lines[1:], start=2)]
        check_ids(path, ((r["split"], r["draw"], r["sample"], r["target"]) for r in rows),
                  ((s, d, sample, j) for s in splits for d, sample, j, _ in pinned[s]),
                  "(split, draw, sample, target)")
        by_key = {(r["split"], r["draw"], r["sample"], r["target"]): r for r in rows}
        dim = indexes[splits[0]].labels.shape[1]
        metrics = {}
        for s in splits:
            preds = np.empty((len(pinned[s]), dim), np.float32)
            for i, (draw, sample, j, context) in enumerate(pinned[s]):
                entry = by_key[(s, draw, sample, j)]
                where = f"line {entry['line']} ({s}, draw {draw}, sample {sample}, target {j})"
                if entry["context"] != context:
                    raise refuse(path, f"{where}: predicted from contexts {entry['context']}, the pinned "
                                       f"episode's are {context}")
                preds[i] = finite_numbers(path, f"{where} prediction", entry["prediction"], dim)
            labels = indexes[s].labels[[sample for _, sample, _, _ in pinned[s]]]
            metrics[s] = score(bench, preds, labels)
        info = {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": m} for m in bench.metrics}
        return Scored(metrics, info, {"eval_draws": bench.eval_draws})


def _read_lines(path: Path) -> list[str]:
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


def _check_header(path: Path, line: str, bench: BenchmarkDataset, dataset: Dataset,
                  fingerprint: str | None) -> None:
    head = _json(path, 1, line)
    if not isinstance(head, dict) or head.get("format") != FORMAT or head.get("kind") != "regression":
        raise refuse(path, f"line 1 is not a {FORMAT} header for regression (docs/submit.md)")
    if head.get("version") != 1:
        raise refuse(path, f"format version {head.get('version')!r} is not supported (this mvsuite reads 1)")
    if head.get("dataset") != bench.name:
        raise refuse(path, f"predictions for dataset {head.get('dataset')!r}, not {bench.name!r}")
    declared = str(head.get("fingerprint"))
    if declared != dataset.card.fingerprint or (fingerprint and not declared.startswith(fingerprint)):
        raise refuse(path, f"predictions on data with fingerprint {declared[:12]}, not the pinned "
                           f"{dataset.card.fingerprint[:12]} of {bench.name}/{dataset.card.preset}")


def _entry(path: Path, n: int, line: str) -> dict[str, Any]:
    entry = _json(path, n, line)
    if not isinstance(entry, dict) or set(entry) != set(FIELDS):
        raise refuse(path, f"line {n}: expected exactly the keys {', '.join(FIELDS)}")
    for key in ("draw", "sample", "target"):
        if isinstance(entry[key], bool) or not isinstance(entry[key], int):
            raise refuse(path, f"line {n}: {key} must be an integer, got {entry[key]!r}")
    if not isinstance(entry["split"], str):
        raise refuse(path, f"line {n}: split must be a string, got {entry['split']!r}")
    if not isinstance(entry["context"], list):
        raise refuse(path, f"line {n}: context must be a list of rows")
    return {**entry, "line": n}
