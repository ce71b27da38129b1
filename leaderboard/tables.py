"""Leaderboard tables in the thesis' shape, built from accepted result records.

One table per (dataset, preset); a row per method variant (a record's ``label``, e.g.
``cnp (max, FCL) + DA``, or else its method); for each evaluation split present (``test_ic``
as IC, ``test_cc`` as CC) the headline metric and then every other metric that all the table's
records with that split report. A cell is the mean ± sample standard deviation (n − 1) over seeds,
and the mean alone for a single seed (whose spread is unknown, not zero); the best mean of each
column is bold. Numbers in a column share one number of decimals: enough for three significant
digits of the largest mean, at least two.

The CSV is safe to open in a spreadsheet: a text cell that a spreadsheet would run as a formula
(it starts with ``=``, ``+``, ``-`` or ``@``, after any leading whitespace, or with a tab or a
carriage return) gets a leading ``'``, as OWASP's advice on CSV injection has it, so that
``=HYPERLINK(...)`` shows as text. Numeric columns (mean, std, n) are numbers this module formats
itself and are written as they are: a negative mean stays ``-0.25``, a number, not text.
"""

from __future__ import annotations

import csv
import io
import math
import statistics
from collections.abc import Iterable
from dataclasses import dataclass

from leaderboard.records import ResultRecord

EVAL_SPLITS = {"test_ic": "IC", "test_cc": "CC"}  # table order; val_ic is for selection only
MISSING = "—"
CLUSTERING = "clustering"  # the columns of a clustering table take the records' clustering scores
CLUSTER_ORDER = ("cluster_ari", "mutual_info", "silhouette", "calinski_harabasz", "davies_bouldin")
PER_CATEGORY = "per_category:"  # + a split: columns are that split's categories, cells the headline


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

    @property
    def n(self) -> int:
        return len(self.seeds)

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
        means = [abs(c.mean) for c in self._column(j) if math.isfinite(c.mean) and c.mean != 0]
        if not means:
            return 2
        return min(6, max(2, 2 - math.floor(math.log10(max(means)))))

    def best(self, j: int) -> frozenset[int]:
        """Rows whose mean in column j is the best, as displayed (ties are all best)."""
        sign = 1 if self.columns[j].higher_is_better else -1
        means = {i: row.cells[j].mean for i, row in enumerate(self.rows)
                 if row.cells[j] is not None and math.isfinite(row.cells[j].mean)}
        if not means:
            return frozenset()
        d = self.decimals(j)
        top = fixed(max(means.values(), key=lambda m: sign * m), d)
        return frozenset(i for i, m in means.items() if fixed(m, d) == top)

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
    """Tables sorted by (dataset, preset), rows by name.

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
    by_row: dict[tuple[str, str], list[ResultRecord]] = {}
    for record in records:
        by_row.setdefault((row_name(record), record.method), []).append(record)
    rows = tuple(_row(runs, columns) for _, runs in sorted(by_row.items()))
    test = first.eval_dataset["fingerprint"] if first.eval_dataset else None
    return Table(table_dataset(first), first.preset, first.fingerprint, first.recipe, first.recipe_version,
                 first.variant, first.headline, tuple(columns), rows, test, first.eval_draws)


def _row(runs: list[ResultRecord], columns: list[Column]) -> Row:
    cells = []
    for col in columns:
        values = [scores[col.metric] for r in runs
                  if (scores := _scores(r, col.split)) is not None and col.metric in scores]
        # fmean sums exactly and stdev works in fractions, so record order cannot change a digit
        cells.append(Cell(statistics.fmean(values), statistics.stdev(values) if len(values) > 1 else math.nan,
                          len(values)) if values else None)
    versions = sorted({r.method_version for r in runs})
    return Row(runs[0].method, ", ".join(versions), tuple(r.seed for r in runs), tuple(cells), runs[0].label)


# --- renderings --------------------------------------------------------------------------------------

def markdown_escape(text: str) -> str:
    """Text safe inside a Markdown table cell: HTML escaped, no live ``|``, emphasis or code marks."""
    out = text.replace("\\", "\\\\").replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    for ch in "|*_`[]":
        out = out.replace(ch, "\\" + ch)
    return " ".join(out.split())  # a newline would end the table row


def markdown_table(table: Table) -> str:
    """The table as GitHub-flavoured Markdown (no trailing newline)."""
    header = ["Method", "n"] + [markdown_escape(c.heading) for c in table.columns]
    align = [":---"] + ["---:"] * (len(header) - 1)
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(align) + " |"]
    best = [table.best(j) for j in range(len(table.columns))]
    for i, row in enumerate(table.rows):
        cells = [markdown_escape(row.name), str(row.n)]
        for j in range(len(table.columns)):
            text = table.cell_text(i, j)
            cells.append(f"**{text}**" if i in best[j] else text)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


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
              "higher_is_better", "mean", "std", "n", "row")  # label: the metric's; row: the table row's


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
                             spreadsheet_text(row.name)])
    return buf.getvalue()
