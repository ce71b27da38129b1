"""Which result records may enter the tables, and why the others may not (one reason each).

The caller supplies what the registry knows (method names and pinned fingerprints), so this module
stays free of ``benchmarks``; what each metric name means (its direction and range) is declared in
:mod:`leaderboard.metrics`. Records are judged in the order given; a duplicate or inconsistent
record is the later one, and its reason names the earlier file. Which test splits a table shows
does not depend on the order: every split that some record of the table has (among those citing
the pinned data), so a record without one of them is incomplete wherever it comes.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator

from leaderboard.metrics import METRICS
from leaderboard.records import RecordError, ResultRecord
from leaderboard.tables import table_dataset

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
    non-finite metric values (curves, per-category metrics and clustering scores included), or the
    headline missing from a test split it has; a metric that :mod:`leaderboard.metrics` does not
    declare, a ``metric_info`` direction other than the declared one, or a value outside the
    declared range; a test split missing that another record of the same table has; a headline,
    metric description, number of evaluation draws or method version that disagrees with an
    accepted record of the same table (or method); a seed already accepted for the same table row
    (method and label) on the same (dataset, preset).
    """
    items = [(str(path), item) for path, item in records_with_paths]
    shown = _shown_splits(items, known_methods, pinned)
    accepted: list[ResultRecord] = []
    rejected: list[tuple[str, str]] = []
    seeds: dict[tuple[str, str, str, str, int, bool], str] = {}
    tables: dict[tuple[str, str], tuple[str, ResultRecord]] = {}
    methods: dict[tuple[str, str, str, bool], tuple[str, ResultRecord]] = {}
    for path, item in items:
        reason = (_schema(item) or _known(item, known_methods, pinned) or _finite(item)
                  or _declared(item) or _complete(item, shown) or _consistent(item, tables, methods))
        if reason is None:
            row = item.label or item.method
            # a submission's row is apart from the run's it may re-score (`leaderboard.tables`)
            seed_key = (item.method, row, item.dataset, item.preset, item.seed, item.submission is not None)
            if seed_key in seeds:
                reason = (f"duplicate seed {item.seed} for {row} on {item.dataset}/{item.preset} "
                          f"(first in {seeds[seed_key]})")
        if reason is not None:
            rejected.append((path, reason))
            continue
        accepted.append(item)
        seeds[seed_key] = path
        tables.setdefault((item.dataset, item.preset), (path, item))
        methods.setdefault(_method_key(item), (path, item))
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
    if record.method not in known_methods and record.submission is None:  # a submission's method is anyone's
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


def _values(record: ResultRecord) -> Iterator[tuple[str, str, float]]:
    """(where, metric, value) for every number a table or plot can show, in a fixed order."""
    for split in sorted(record.metrics):
        for metric, value in sorted(record.metrics[split].items()):
            yield f"{split}.{metric}", metric, value
    for split in sorted(record.per_category):
        for category, values in sorted(record.per_category[split].items()):
            for metric, value in sorted(values.items()):
                yield f"per_category.{split}.{category}.{metric}", metric, value
    for name, curve in sorted(record.curves.items()):
        for split, values in sorted(curve["splits"].items()):
            for i, value in enumerate(values):
                yield f"curves.{name}.{split}[{i}]", curve["metric"], value
    if record.clustering is not None:
        for score, value in sorted(record.clustering["scores"].items()):
            yield f"clustering.scores.{score}", score, value


def _finite(record: ResultRecord) -> str | None:
    for where, _, value in _values(record):
        if not math.isfinite(value):
            return f"non-finite metric {where} = {value}"
    present = [s for s in TEST_SPLITS if s in record.metrics]
    if not present:
        return "missing metrics: no test split (test_ic or test_cc)"
    for split in present:
        if record.headline not in record.metrics[split]:
            return f"missing metric: headline {record.headline!r} not in {split}"
    return None


def _declared(record: ResultRecord) -> str | None:
    # metric_info describes every metric the record holds (the schema checks it), so checking its
    # names covers the metrics, curves, per-category metrics and clustering scores
    for metric, info in sorted(record.metric_info.items()):
        if metric not in METRICS:
            return f"undeclared metric {metric!r} (leaderboard/metrics.py gives no direction or range for it)"
        if info["higher_is_better"] != METRICS[metric].higher_is_better:
            return (f"metric_info says {metric} is {_better(info['higher_is_better'])}, but it is declared "
                    f"{_better(METRICS[metric].higher_is_better)}")
    for where, metric, value in _values(record):
        if not METRICS[metric].contains(value):
            return f"impossible metric {where} = {value}: {metric} is {METRICS[metric].range_text}"
    return None


def _better(higher: bool) -> str:
    return "higher-is-better" if higher else "lower-is-better"


def _table_key(record: ResultRecord) -> tuple[str, str]:
    return table_dataset(record), record.preset


def _shown_splits(items: list[tuple[str, ResultRecord | Exception]], known_methods: set[str],
                  pinned: dict[tuple[str, str], str]) -> dict[tuple[str, str], dict[str, str]]:
    """table -> {test split: the first file that has it} over the records that cite pinned data."""
    shown: dict[tuple[str, str], dict[str, str]] = {}
    for path, item in items:
        if _schema(item) is None and _known(item, known_methods, pinned) is None:
            splits = shown.setdefault(_table_key(item), {})
            for split in TEST_SPLITS:
                if split in item.metrics:
                    splits.setdefault(split, path)
    return shown


def _complete(record: ResultRecord, shown: dict[tuple[str, str], dict[str, str]]) -> str | None:
    having = shown[_table_key(record)]
    for split in TEST_SPLITS:
        if split in having and split not in record.metrics:
            dataset, preset = _table_key(record)
            return f"missing split {split}, which the {dataset}/{preset} table shows (from {having[split]})"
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
    key = _method_key(record)
    if key in methods:
        first_path, first = methods[key]
        if record.method_version != first.method_version:
            return (f"method_version {record.method_version!r} differs from {first.method_version!r} "
                    f"in {first_path} for {record.method} on {record.dataset}/{record.preset}")
    return None


def _method_key(record: ResultRecord) -> tuple[str, str, str, bool]:
    """A row averages one method version; a submission (version "submission") is a row of its own."""
    return record.method, record.dataset, record.preset, record.submission is not None


def _one_line(exc: Exception) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__
