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

from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.registry import BenchmarkDataset
from benchmarks.regression.episodes import eval_rows
from benchmarks.regression.task import score
from benchmarks.submission import Scored, jsonl
from benchmarks.submission.checks import finite_numbers
from benchmarks.task import TEST_SPLITS
from benchmarks.task_index import TaskIndex
from generators.dataset import Dataset
from leaderboard.files import write_atomic

FIELDS = ("split", "draw", "sample", "target", "context", "prediction")


def episodes(index: TaskIndex, bench: BenchmarkDataset) -> list[tuple[int, int, int, list[int]]]:
    """(draw, sample, target, context rows) of every scored target of a test split, in scoring order."""
    k = index.max_context(bench.eval_context)
    out = []
    for draw, _, rows in eval_rows(index, k, bench.targets, bench.eval_draws):
        context = [int(r) for r in rows[:k]]
        out += [(draw, int(sample), j, context) for j, sample in enumerate(rows[k:])]
    return out


class RegressionPredictions:
    name: ClassVar[str] = "mvsuite-predictions-jsonl"
    suffix: ClassVar[str] = ".jsonl"

    @staticmethod
    def write(task: Any, dataset: Dataset, path: Path) -> None:
        lines = jsonl.entries(task.predictions, lambda split: episodes(task.indexes[split], task.bench),
                              "prediction", lambda pred: [float(v) for v in pred])
        write_atomic(path, jsonl.write_lines(jsonl.header("regression", task.bench, dataset), lines))

    @staticmethod
    def score(path: Path, bench: BenchmarkDataset, dataset: Dataset, fingerprint: str | None) -> Scored:
        rows = jsonl.read(path, "regression", FIELDS, bench, dataset, fingerprint)
        splits = [s for s in TEST_SPLITS if s in dataset.splits]
        indexes = {s: TaskIndex(dataset, s, bench.inputs, bench.label, bench.task_key) for s in splits}
        pinned = {s: episodes(indexes[s], bench) for s in splits}
        found = jsonl.pinned_entries(path, rows, pinned)
        dim = indexes[splits[0]].labels.shape[1]
        metrics = {}
        for s in splits:
            preds = np.empty((len(pinned[s]), dim), np.float32)
            for i, (entry, where) in enumerate(found[s]):
                preds[i] = finite_numbers(path, f"{where} prediction", entry["prediction"], dim)
            labels = indexes[s].labels[[sample for _, sample, _, _ in pinned[s]]]
            metrics[s] = score(bench, preds, labels)
        info = {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": m} for m in bench.metrics}
        return Scored(metrics, info, {"eval_draws": bench.eval_draws})
