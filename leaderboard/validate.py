"""Which result records may enter the tables, and why the others may not (one reason each).

The caller supplies what the registry knows (method names and pinned fingerprints), so this module
stays free of ``benchmarks``. Records are judged in the order given; a duplicate or inconsistent
record is the later one, and its reason names the earlier file.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from leaderboard.records import RecordError, ResultRecord

TEST_SPLITS = ("test_ic", "test_cc")


def validate(records_with_paths: Iterable[tuple[str, ResultRecord | Exception]],
             known_methods: set[str], pinned: dict[tuple[str, str], str],
             ) -> tuple[list[ResultRecord], list[tuple[str, str]]]:
    """Split records into (accepted, [(path, reason), ...]).

    ``records_with_paths`` holds (path, record) pairs, or (path, error) for a file that could not be
    read, as :func:`leaderboard.records.load_records` returns them. ``pinned`` maps (dataset,
    preset) to the registry's fingerprint. A record is rejected for the first of: unreadable or bad
    schema; unknown method; unknown (dataset, preset); fingerprint other than the pinned one (of the
    test dataset too, for a record tested on another one);
    non-finite metric values (curves and clustering scores included), or the headline missing from
    a test split it has; a headline, metric description, number of evaluation draws or method
    version that disagrees with an accepted record of the same table (or method); a seed already
    accepted for the same table row (method and label) on the same (dataset, preset).
    """
    accepted: list[ResultRecord] = []
    rejected: list[tuple[str, str]] = []
    seeds: dict[tuple[str, str, str, str, int], str] = {}
    tables: dict[tuple[str, str], tuple[str, ResultRecord]] = {}
    methods: dict[tuple[str, str, str], tuple[str, ResultRecord]] = {}
    for path, item in records_with_paths:
        path = str(path)
        reason = (_schema(item) or _known(item, known_methods, pinned) or _finite(item)
                  or _consistent(item, tables, methods))
        if reason is None:
            row = item.label or item.method
            seed_key = (item.method, row, item.dataset, item.preset, item.seed)
            if seed_key in seeds:
                reason = (f"duplicate seed {item.seed} for {row} on {item.dataset}/{item.preset} "
                          f"(first in {seeds[seed_key]})")
        if reason is not None:
            rejected.append((path, reason))
            continue
        accepted.append(item)
        seeds[seed_key] = path
        tables.setdefault((item.dataset, item.preset), (path, item))
        methods.setdefault((item.method, item.dataset, item.preset), (path, item))
    return accepted, rejected


def _schema(item: ResultRecord | Exception) -> str | None:
    if isinstance(item, RecordError):
        return f"bad record: {item}"
    if isinstance(item, Exception):
        return f"unreadable: {_one_line(item)}"
    if not isinstance(item, ResultRecord):
        return f"bad record: not a ResultRecord but {type(item).__name__}"
    return None


def _known(record: ResultRecord, known_methods: set[str], pinned: dict[tuple[str, str], str]) -> str | None:
    if record.method not in known_methods:
        return f"unknown method {record.method!r}"
    key = (record.dataset, record.preset)
    if key not in pinned:
        return f"unknown dataset/preset {record.dataset}/{record.preset} (no pinned fingerprint)"
    if record.fingerprint != pinned[key]:
        return (f"fingerprint {record.fingerprint[:12]}… differs from the pinned {pinned[key][:12]}… "
                f"for {record.dataset}/{record.preset}")
    if record.eval_dataset:  # tested on another dataset (--eval-dataset): that one must be pinned too
        test, fingerprint = record.eval_dataset["dataset"], record.eval_dataset["fingerprint"]
        if (test, record.preset) not in pinned:
            return f"unknown test dataset/preset {test}/{record.preset} (no pinned fingerprint)"
        if fingerprint != pinned[(test, record.preset)]:
            return (f"test fingerprint {fingerprint[:12]}… differs from the pinned "
                    f"{pinned[(test, record.preset)][:12]}… for {test}/{record.preset}")
    return None


def _finite(record: ResultRecord) -> str | None:
    for split in sorted(record.metrics):
        for metric, value in sorted(record.metrics[split].items()):
            if not math.isfinite(value):
                return f"non-finite metric {split}.{metric} = {value}"
    for name, curve in sorted(record.curves.items()):
        for split, values in sorted(curve["splits"].items()):
            if not all(math.isfinite(v) for v in values):
                return f"non-finite value in curves.{name}.{split}"
    if record.clustering is not None:
        for score, value in sorted(record.clustering["scores"].items()):
            if not math.isfinite(value):
                return f"non-finite clustering score {score} = {value}"
    present = [s for s in TEST_SPLITS if s in record.metrics]
    if not present:
        return "missing metrics: no test split (test_ic or test_cc)"
    for split in present:
        if record.headline not in record.metrics[split]:
            return f"missing metric: headline {record.headline!r} not in {split}"
    return None


def _consistent(record: ResultRecord, tables: dict, methods: dict) -> str | None:
    # Cells of one table share a header (labels, which way is better) and a row averages one method
    # version: a record that disagrees would make the table say something no record says.
    if (record.dataset, record.preset) in tables:
        first_path, first = tables[(record.dataset, record.preset)]
        where = f"{record.dataset}/{record.preset}"
        if record.headline != first.headline:
            return f"headline {record.headline!r} differs from {first.headline!r} in {first_path} for {where}"
        for metric in sorted(set(record.metric_info) & set(first.metric_info)):
            if record.metric_info[metric] != first.metric_info[metric]:
                return f"metric_info for {metric!r} differs from {first_path} for {where}"
        if record.eval_draws != first.eval_draws:
            return (f"scored on {record.eval_draws} evaluation draws, {first_path} on "
                    f"{first.eval_draws}, for {where}")
    key = (record.method, record.dataset, record.preset)
    if key in methods:
        first_path, first = methods[key]
        if record.method_version != first.method_version:
            return (f"method_version {record.method_version!r} differs from {first.method_version!r} "
                    f"in {first_path} for {record.method} on {record.dataset}/{record.preset}")
    return None


def _one_line(exc: Exception) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
