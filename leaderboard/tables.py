"""Leaderboard tables in the thesis' shape, built from accepted result records.

One table per (dataset, preset); a row per method variant (a record's ``label``, e.g.
``cnp (max, FCL) + DA``, or else its method), self-reported (`mvbench run`'s own evaluation) and
re-scored (`mvbench submit`) records apart; for each evaluation split present (``test_ic`` as IC,
``test_cc`` as CC) the headline metric and then every other metric that all the table's records
with that split report. A cell is the mean ± sample standard deviation (n − 1) over seeds, and the
mean alone for a single seed (whose spread is unknown, not zero).

Rows are sorted by the first headline column, best first (the direction `leaderboard.metrics`
declares, as the records' ``metric_info`` says), rows without it last; a floor method's row
(`FLOOR_METHODS`: the context mean for regression) is sorted with the others, so that it shows what
beats it. Numbers in a column share one number of decimals, chosen from the spread: one
significant digit of the column's smallest non-zero standard deviation (without any spread, three
significant digits of the largest mean, at least two). The best mean of a column is bold only when
it beats the next best by more than the larger standard deviation of the two (`BOLD_RULE`).

The CSV is safe to open in a spreadsheet: a text cell that a spreadsheet would run as a formula
(it starts with ``=``, ``+``, ``-`` or ``@``, after any leading whitespace, or with a tab or a
carriage return) gets a leading ``'``, as OWASP's advice on CSV injection has it, so that
``=HYPERLINK(...)`` shows as text. Numeric columns (mean, std, n) are numbers this module formats
itself and are written as they are: a negative mean stays ``-0.25``, a number, not text.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import re
import statistics
from collections.abc import Iterable
from dataclasses import dataclass

from leaderboard.records import ResultRecord

EVAL_SPLITS = {"test_ic": "IC", "test_cc": "CC"}  # table order; val_ic is for selection only
MISSING = "—"
CLUSTERING = "clustering"  # the columns of a clustering table take the records' clustering scores
CLUSTER_ORDER = ("cluster_ari", "mutual_info", "silhouette", "calinski_harabasz", "davies_bouldin")
PER_CATEGORY = "per_category:"  # + a split: columns are that split's categories, cells the headline
# The methods whose rows are a table's floor: predict without learning from the images
FLOOR_METHODS = ("context-mean", "no-context", "random")
BOLD_RULE = ("the best mean of a column is bold only where it beats the next best by more than the "
             "larger standard deviation of the two (so never for one seed, whose spread is unknown)")


@dataclass(frozen=True)
class Column:
    split: str
    metric: str
    label: str
    higher_is_better: bool

    @property
    def heading(self) -> str:
        arrow = "↑" if self.higher_is_better else "↓"
        split = EVAL_SPLITS.get(self.split.removeprefix(PER_CATEGORY))
        return f"{split} {self.label} {arrow}" if split else f"{self.label} {arrow}"


@dataclass(frozen=True)
class Cell:
    mean: float
    std: float  # NaN for one seed: a sample standard deviation needs two
    n: int  # seeds behind the cell


@dataclass(frozen=True)
class Row:
    method: str
    method_version: str
    seeds: tuple[int, ...]
    cells: tuple[Cell | None, ...]  # one per column; None where the method has no such split
    label: str | None = None  # the records' label: the method and its variant
    submitted: bool = False  # re-scored by `mvbench submit`, not the run's own evaluation
    commits: tuple[str, ...] = ()  # the records' code commits (git), distinct, sorted
    records: tuple[ResultRecord, ...] = ()  # behind the row, by seed

    @property
    def n(self) -> int:
        return len(self.seeds)

    @property
    def floor(self) -> bool:
        return self.method in FLOOR_METHODS

    @property
    def name(self) -> str:
        """What the table calls the row."""
        return self.label or self.method


@dataclass(frozen=True)
class Table:
    dataset: str
    preset: str
    fingerprint: str
    recipe: str
    recipe_version: str
    variant: str | None
    headline: str
    columns: tuple[Column, ...]
    rows: tuple[Row, ...]
    test_fingerprint: str | None = None  # a train->test table's test dataset (--eval-dataset)
    eval_draws: int = 1  # draws of each test task behind every score (one per table: `validate`)

    @property
    def n_records(self) -> int:
        return sum(row.n for row in self.rows)

    @property
    def seeds(self) -> tuple[int, ...]:
        return tuple(sorted({s for row in self.rows for s in row.seeds}))

    def decimals(self, j: int) -> int:
        """One significant digit of the column's smallest spread; without one, three of its largest mean."""
        spreads = [c.std for c in self._column(j) if c.n > 1 and math.isfinite(c.std) and c.std > 0]
        if spreads:
            return min(6, max(0, -math.floor(math.log10(min(spreads)))))
        means = [abs(c.mean) for c in self._column(j) if math.isfinite(c.mean) and c.mean != 0]
        if not means:
            return 2
        return min(6, max(2, 2 - math.floor(math.log10(max(means)))))

    def best(self, j: int) -> frozenset[int]:
        """The row whose mean in column j is bold (`BOLD_RULE`), or none."""
        sign = 1 if self.columns[j].higher_is_better else -1
        ranked = sorted((i for i, row in enumerate(self.rows)
                         if row.cells[j] is not None and math.isfinite(row.cells[j].mean)),
                        key=lambda i: -sign * self.rows[i].cells[j].mean)
        if len(ranked) < 2:
            return frozenset()
        first, second = self.rows[ranked[0]].cells[j], self.rows[ranked[1]].cells[j]
        if first.n < 2 or second.n < 2:
            return frozenset()
        gap = sign * (first.mean - second.mean)
        return frozenset({ranked[0]}) if gap > max(first.std, second.std) else frozenset()

    @property
    def sort_column(self) -> int | None:
        """The column rows are sorted by: the first headline column, else the first column."""
        if not self.columns:
            return None
        return next((j for j, c in enumerate(self.columns) if c.metric == self.headline), 0)

    def cell_text(self, i: int, j: int) -> str:
        """``mean ± std`` in the column's decimals (the mean alone from one seed), with ``(n=k)`` where
        fewer seeds than the row's n."""
        cell = self.rows[i].cells[j]
        if cell is None:
            return MISSING
        d = self.decimals(j)
        text = fixed(cell.mean, d) if cell.n == 1 else f"{fixed(cell.mean, d)} ± {fixed(cell.std, d)}"
        return text if cell.n == self.rows[i].n else f"{text} (n={cell.n})"

    def _column(self, j: int) -> list[Cell]:
        return [row.cells[j] for row in self.rows if row.cells[j] is not None]


def fixed(x: float, decimals: int) -> str:
    """``x`` with ``decimals`` decimals, without the ``-0.00`` that rounding a tiny negative gives."""
    text = f"{x:.{decimals}f}"
    return text[1:] if text.startswith("-") and not any(ch in "123456789" for ch in text) else text


def row_name(record: ResultRecord) -> str:
    """The table row a record belongs to."""
    return record.label or record.method


def build_tables(records: Iterable[ResultRecord]) -> list[Table]:
    """Tables sorted by (dataset, preset), rows by the headline, best first (ties by name).

    Expects records accepted by :func:`leaderboard.validate.validate`; raises ValueError where a
    table's records cite different fingerprints or headlines, which validation rules out.
    """
    return [_table(group, tuple(EVAL_SPLITS)) for group in _groups(records)]


def build_clustering_tables(records: Iterable[ResultRecord]) -> list[Table]:
    """Tables of the clustering scores of task representations (thesis Table 3.11), one per
    (dataset, preset) where some record has them; a row per variant with scores."""
    having = [r for r in records if r.clustering is not None]
    return [_table(group, (CLUSTERING,)) for group in _groups(having)]


def build_category_tables(records: Iterable[ResultRecord]) -> list[Table]:
    """Tables of the headline metric per category of each test split (the thesis' Tables 4.3 and
    4.4), one per (dataset, preset) where some record has per-category metrics."""
    having = [r for r in records if r.per_category]
    return [_table(group, tuple(PER_CATEGORY + s for s in EVAL_SPLITS)) for group in _groups(having)]


def table_dataset(record: ResultRecord) -> str:
    """The dataset a table is for: the training one, or ``train->test`` when the test splits came
    from another benchmark dataset (``--eval-dataset``)."""
    return f"{record.dataset}->{record.eval_dataset['dataset']}" if record.eval_dataset else record.dataset


def _groups(records: Iterable[ResultRecord]) -> list[list[ResultRecord]]:
    groups: dict[tuple[str, str], list[ResultRecord]] = {}
    for record in records:
        groups.setdefault((table_dataset(record), record.preset), []).append(record)
    return [sorted(groups[key], key=lambda r: (row_name(r), r.method, r.seed)) for key in sorted(groups)]


def _scores(record: ResultRecord, split: str) -> dict[str, float] | None:
    if split.startswith(PER_CATEGORY):
        categories = record.per_category.get(split.removeprefix(PER_CATEGORY))
        return {c: v[record.headline] for c, v in categories.items()} if categories else None
    if split == CLUSTERING:
        return record.clustering["scores"] if record.clustering is not None else None
    return record.metrics.get(split)


def _table(records: list[ResultRecord], splits: tuple[str, ...]) -> Table:
    first = records[0]
    where = f"{first.dataset}/{first.preset}"
    for attr in ("fingerprint", "headline"):
        values = sorted({getattr(r, attr) for r in records})
        if len(values) > 1:
            raise ValueError(f"records for {where} differ in {attr}: {', '.join(values)}; "
                             "validate them first")
    columns = []
    for split in splits:
        having = [r for r in records if _scores(r, split) is not None]
        if not having:
            continue
        common = set.intersection(*(set(_scores(r, split)) for r in having))
        if split.startswith(PER_CATEGORY):  # category columns: the headline's direction
            headline = first.metric_info[first.headline]
            columns += [Column(split, c, c, headline["higher_is_better"])
                        for c in sorted(set.union(*(set(_scores(r, split)) for r in having)))]
            continue
        first_ones = [m for m in (CLUSTER_ORDER if split == CLUSTERING else (first.headline,)) if m in common]
        ordered = first_ones + sorted(common - set(first_ones))
        for metric in ordered:
            info = next(r.metric_info[metric] for r in having)
            columns.append(Column(split, metric, info["label"], info["higher_is_better"]))
    by_row: dict[tuple[str, str, bool], list[ResultRecord]] = {}
    for record in records:
        by_row.setdefault((row_name(record), record.method, record.submission is not None), []).append(record)
    rows = [_row(runs, columns) for _, runs in sorted(by_row.items())]
    test = first.eval_dataset["fingerprint"] if first.eval_dataset else None
    table = Table(table_dataset(first), first.preset, first.fingerprint, first.recipe, first.recipe_version,
                  first.variant, first.headline, tuple(columns), tuple(rows), test, first.eval_draws)
    j = table.sort_column
    if j is not None:
        sign = 1 if columns[j].higher_is_better else -1
        # sorted() is stable: rows with equal scores stay in name order
        rows.sort(key=lambda row: (row.cells[j] is None or not math.isfinite(row.cells[j].mean),
                                   -sign * row.cells[j].mean if row.cells[j] is not None else 0.0))
    return dataclasses.replace(table, rows=tuple(rows))


def _row(runs: list[ResultRecord], columns: list[Column]) -> Row:
    cells = []
    for col in columns:
        values = [scores[col.metric] for r in runs
                  if (scores := _scores(r, col.split)) is not None and col.metric in scores]
        # fmean sums exactly and stdev works in fractions, so record order cannot change a digit
        cells.append(Cell(statistics.fmean(values), statistics.stdev(values) if len(values) > 1 else math.nan,
                          len(values)) if values else None)
    versions = sorted({r.method_version for r in runs})
    commits = tuple(sorted({r.git_commit for r in runs if r.git_commit}))
    return Row(runs[0].method, ", ".join(versions), tuple(r.seed for r in runs), tuple(cells), runs[0].label,
               runs[0].submission is not None, commits, tuple(runs))


# --- renderings --------------------------------------------------------------------------------------

def markdown_escape(text: str) -> str:
    """Text that Markdown shows as itself in a table cell or heading: a backslash before each character
    it would read as markup (``\\ | * _ ` [ ] ~ <``, and ``&`` where it would start an entity), the
    rest as it is, so ``a->b`` reads ``a->b``; whitespace runs become one space (a newline would end
    the table row)."""
    out = re.sub(r"([\\|*_`\[\]~<])", r"\\\1", text)
    out = re.sub(r"&(?=#?\w+;)", r"\\&", out)
    return " ".join(out.split())


# what makes a spreadsheet read a cell as a formula (OWASP, "CSV Injection")
_FORMULA_START = ("=", "+", "-", "@")
_FORMULA_WHITESPACE = ("\t", "\r")


def spreadsheet_text(text: str) -> str:
    """``text`` as a CSV cell that a spreadsheet shows as text, never runs: ``'`` in front of a cell
    that would start a formula (see the module docstring)."""
    if text.startswith(_FORMULA_WHITESPACE) or text.lstrip().startswith(_FORMULA_START):
        return "'" + text
    return text


CSV_FIELDS = ("dataset", "preset", "fingerprint", "method", "method_version", "split", "metric", "label",
              "higher_is_better", "mean", "std", "n", "row", "scoring", "git_commit")
# label: the metric's; row: the table row's; scoring: self-reported or re-scored; git_commit: the records'


def csv_text(table: Table) -> str:
    """One line per (method, column) with the raw mean, std and n (floats at full precision; std is
    empty for one seed); text cells pass through :func:`spreadsheet_text`."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_FIELDS)
    for row in table.rows:
        for col, cell in zip(table.columns, row.cells, strict=True):
            if cell is None:
                continue
            text = (table.dataset, table.preset, table.fingerprint, row.method, row.method_version,
                    col.split, col.metric, col.label)
            writer.writerow([*map(spreadsheet_text, text), str(col.higher_is_better).lower(),
                             repr(cell.mean), "" if cell.n == 1 else repr(cell.std), cell.n,
                             spreadsheet_text(row.name), "re-scored" if row.submitted else "self-reported",
                             spreadsheet_text(" ".join(row.commits))])
    return buf.getvalue()
