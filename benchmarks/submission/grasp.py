"""Grasp predictions as JSON Lines, keyed by the shards' sample ids: the offline error rate only.

Line 1 is the header of `benchmarks.submission.jsonl` with ``"kind": "grasp"``; every other line one
target grasp trial of the fixed evaluation draws at K = ``eval_context`` context trials
(`benchmarks.grasp.episodes.eval_rows`: one draw per object, so ``draw`` is 0; the K contexts are the
first K of the object's drawn rows, the targets all from the largest K of the error curve on):

    {"split": "test_ic", "draw": 0, "sample": 41, "target": 0, "context": [40, 43, 38], "score": 0.83}

``score`` is the predicted probability that the grasp succeeds, in [0, 1]; it is scored as float32
(as the kind scores a method's) by the grasp error rate (Eq. 7.3, success above 0.5). Every other
metric of the kind is a closed-loop accuracy (Eq. 7.4, in the dataset's simulator or another): it
executes the method's choice among freshly sampled candidates in each object's simulator, which a
file of scores cannot carry, so a submission's record has the error rate alone
(``config.not_rescored`` names the others). The error against K is not re-scored either: the file
holds the scores at one K.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from benchmarks.grasp.episodes import eval_rows
from benchmarks.grasp.task import LABELS, GraspTask
from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.metrics.grasping import grasp_error_rate
from benchmarks.registry import BenchmarkDataset
from benchmarks.submission import Scored, jsonl
from benchmarks.submission.checks import finite_numbers, refuse
from benchmarks.task import TEST_SPLITS, Plan
from generators.dataset import Dataset
from leaderboard.files import write_atomic

FIELDS = ("split", "draw", "sample", "target", "context", "score")
METRIC = "grasp_error_rate"
NOT_IN_FILE = ("the closed loop executes the method's choice in each object's simulator: not in a file of "
               "scores")


def episodes(task: GraspTask, split: str) -> list[tuple[int, int, int, list[int]]]:
    """(draw, sample, target, context rows) of every scored target grasp of a split, in scoring order."""
    k, largest = task.eval_k()
    out = []
    for rows in eval_rows(task.indexes[split], largest):
        context = [int(r) for r in rows[:k]]
        out += [(0, int(sample), j, context) for j, sample in enumerate(rows[largest:])]
    return out


class GraspPredictions:
    name: ClassVar[str] = "mvsuite-grasp-scores-jsonl"
    suffix: ClassVar[str] = ".jsonl"

    @staticmethod
    def write(task: Any, dataset: Dataset, path: Path) -> None:
        lines = jsonl.entries(task.predictions, lambda split: episodes(task, split), "score", float)
        write_atomic(path, jsonl.write_lines(jsonl.header("grasp", task.bench, dataset), lines))

    @staticmethod
    def score(path: Path, bench: BenchmarkDataset, dataset: Dataset, fingerprint: str | None) -> Scored:
        rows = jsonl.read(path, "grasp", FIELDS, bench, dataset, fingerprint)
        task = GraspTask(bench, dataset, Plan())  # the kind's own indexes and evaluation K
        splits = [s for s in TEST_SPLITS if s in task.indexes]
        pinned = {s: episodes(task, s) for s in splits}
        found = jsonl.pinned_entries(path, rows, pinned)
        metrics = {}
        for s in splits:
            scores = np.empty(len(pinned[s]), np.float32)
            for i, (entry, where) in enumerate(found[s]):
                if isinstance(entry["score"], bool) or not isinstance(entry["score"], int | float):
                    raise refuse(path, f"{where}: score {entry['score']!r} is not a number")
                (value,) = finite_numbers(path, f"{where} score", [entry["score"]], 1)
                if not 0.0 <= value <= 1.0:
                    raise refuse(path, f"{where}: score {value} is not a probability in [0, 1]")
                scores[i] = value
            truth = task.indexes[s].trials.labels[[sample for _, sample, _, _ in pinned[s]]]
            metrics[s] = {METRIC: grasp_error_rate(scores, truth)}
        info = {METRIC: {"higher_is_better": HIGHER_IS_BETTER[METRIC], "label": LABELS[METRIC]}}
        k, _ = task.eval_k()
        return Scored(metrics, info, {"eval_context": k},
                      not_rescored={m: NOT_IN_FILE for m in bench.metrics if m != METRIC})
