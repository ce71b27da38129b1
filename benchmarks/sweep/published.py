"""A sweep's runs and the published records (``<publish>/results``), as the reproduce scripts kept them.

A run's record ``out/<variant>/<dataset>-<preset>/seed-<n>.json`` is published as
``<publish>/results/<variant>--<dataset>-<preset>--seed-<n>.json`` (the naming of
`scripts/published_records.py`). Before a sweep runs, a published record is restored into ``out``
where the run has none, so that a fresh clone goes on from what was committed, but only one that
`mvbench run --resume` would keep: made on the data the registry pins now, scored on as many
evaluation draws as it asks now, with the run's steps and hyperparameters.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from benchmarks.registry import pinned_fingerprints
from benchmarks.runner import Prepared, as_requested
from leaderboard.records import RecordError, ResultRecord, load_record


def published_path(board: str | Path, prepared: Prepared) -> Path:
    record = prepared.cfg.record_path()
    return Path(board) / "results" / f"{record.parent.parent.name}--{record.parent.name}--{record.name}"


def restorable(board: str | Path, prepared: Prepared) -> Path | None:
    """The published record that stands for this run, if there is one to keep."""
    path = published_path(board, prepared)
    if prepared.done or not path.exists():
        return None
    try:
        record = load_record(path)
    except RecordError:
        return None
    return path if _on_pinned_data(record) and _same_run(record, prepared) else None


def _on_pinned_data(record: ResultRecord) -> bool:
    pins = pinned_fingerprints()
    if pins.get((record.dataset, record.preset)) != record.fingerprint:
        return False
    test = record.eval_dataset
    return not test or pins.get((test["dataset"], record.preset)) == test["fingerprint"]


def _same_run(record: ResultRecord, prepared: Prepared) -> bool:
    """What `benchmarks.runner.prepare` asks of a finished run's record, and the evaluation protocol."""
    if record.steps != prepared.steps or record.eval_draws != prepared.bench.eval_draws:
        return False
    recorded = as_requested(record.config, prepared.every_hparam, prepared.method_class.defaults)
    return all(recorded.get(k) == v for k, v in prepared.every_hparam.items())


def restore(board: str | Path, prepared: Prepared) -> None:
    target = prepared.cfg.record_path()
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(published_path(board, prepared), target)


def publish(board: str | Path, runs: list[Prepared]) -> list[Path]:
    """Copy the finished records of ``runs`` into ``<board>/results``."""
    out = []
    for prepared in runs:
        record = prepared.cfg.record_path()
        if record.exists():
            target = published_path(board, prepared)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(record, target)
            out.append(target)
    return out
