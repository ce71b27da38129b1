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

A metric of the kind that no file can carry (the closed-loop grasp accuracy needs the policy in the
simulator, PSNR the reconstructions) is in ``Scored.not_rescored`` with the reason, and the
record's ``config.not_rescored`` names it: such a record has the other metrics only.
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
    # metric -> why a file of the format cannot carry it (the record's config says so: not_rescored)
    not_rescored: dict[str, str] = field(default_factory=dict)


FORMATS: Registry[type] = Registry("submission format")
FORMATS.register("regression", "benchmarks.submission.regression:RegressionPredictions")
FORMATS.register("pose", "benchmarks.submission.pose:BopPredictions")
FORMATS.register("grasp", "benchmarks.submission.grasp:GraspPredictions")
FORMATS.register("discovery", "benchmarks.submission.discovery:DiscoveryPredictions")
