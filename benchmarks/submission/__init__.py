"""Submissions: predictions on the pinned test splits, re-scored by the toolkit (`mvbench submit`).

A researcher's file is scored against the ground truth of the benchmark's own data, never trusted:
`mvbench submit PREDICTIONS --dataset D` writes a result record of the schema `mvbench run` writes,
marked with the predictions' format and sha256 (``submission``), and `mvbench report` shows it as
re-scored. `mvbench run --save-predictions` writes the same file for a run's test splits, so a
submission of it gives back the run's metrics (``docs/submit.md`` has the formats).

Each task kind names its format in `FORMATS`; a format is a class with

- ``name`` (the record's ``submission.format``) and ``suffix`` (the file's ending);
- ``write(task, dataset, path)``: the predictions its ``Task`` kept from the last evaluation of
  each test split (``task.predictions``), in the format, atomically;
- ``score(path, bench, dataset, fingerprint)``: a `Scored`, or a `generators.errors.UsageError`
  with a one-line reason for a file that is not the format, is of other data, or misses,
  repeats or invents an id, or holds a non-finite value or a value of the wrong shape.

The grasp and discovery kinds plug in the same way (the formats ``docs/submit.md`` lays out).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from generators.registry import Registry


@dataclass(frozen=True)
class Scored:
    """What a submission gives a record: metrics per test split and what describes them."""

    metrics: dict[str, dict[str, float]]
    metric_info: dict[str, dict[str, Any]]
    config: dict[str, Any] = field(default_factory=dict)  # the evaluation protocol (eval_draws)
    per_category: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict)


FORMATS: Registry[type] = Registry("submission format")
FORMATS.register("regression", "benchmarks.submission.regression:RegressionPredictions")
FORMATS.register("pose", "benchmarks.submission.pose:BopPredictions")
