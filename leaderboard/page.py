"""The published report: ``README.md`` with the tables, a CSV per table beside it, ``index.html``.

Under each dataset's table, where records carry them: the curves, the headline against context size
and against training step (a table and an SVG plot beside it each, `leaderboard.curves`), the
headline per category and the clustering scores of the task representations
(`leaderboard.tables.build_category_tables`, `build_clustering_tables`).

Output is a pure function of the records (no dates, no paths of the machine that built it), so
rebuilding from the same records gives the same bytes, and every file is written atomically.
"""

from __future__ import annotations

import html
import re
from collections.abc import Iterable
from pathlib import Path

from leaderboard.curves import (
    CurveSet,
    build_curves,
    html_curve_table,
    markdown_curve_table,
    svg_name,
    svg_plot,
)
from leaderboard.files import write_atomic
from leaderboard.records import ResultRecord
from leaderboard.tables import (
    EVAL_SPLITS,
    PER_CATEGORY,
    Table,
    build_category_tables,
    build_clustering_tables,
    build_tables,
    csv_text,
    markdown_escape,
    markdown_table,
)

_SAFE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+-]*")
FINGERPRINT_PREFIX = 12

LEGEND = ("Mean ± sample standard deviation (n − 1) over seeds, the mean alone where one seed gives no "
          "spread; n is the number of seeds; the best mean "
          "of each column is in bold (↑ higher is better, ↓ lower is better). IC: `test_ic`, unseen "
          "objects of the training categories; CC: `test_cc`, unseen categories.")
CURVE_NOTES = {  # the note under a curve table, by curve name
    "context_size": "Mean over seeds of each run's headline metric with K context samples (nested contexts, "
                    "the same targets for every K); n is the number of seeds.",
    "validation": "Mean over seeds of each run's headline metric on `val_ic` at each validation during "
                  "training (the best one chose the checkpoint that was tested); n is the number of seeds.",
}
CATEGORY_NOTE = ("The headline metric over the test images of each category (IC: held-out objects of a "
                 "training category, CC: an unseen category), mean ± std over seeds.")
CLUSTER_NOTE = ("k-means (k = number of categories) on the task representations of every test task; ARI and "
                "MI compare the clusters with the categories, SS, CHI and DBI score the clustering itself.")


def _by_table(items: Iterable, key) -> dict[tuple[str, str], list]:
    out: dict[tuple[str, str], list] = {}
    for item in items:
        out.setdefault(key(item), []).append(item)
    return out


def _extras(records: list[ResultRecord]) -> tuple[dict, dict]:
    """Curve sets, and the clustering and per-category tables, by (dataset, preset)."""
    curves = _by_table(build_curves(records), lambda c: (c.dataset, c.preset))
    clusters = _by_table([*build_clustering_tables(records), *build_category_tables(records)],
                         lambda t: (t.dataset, t.preset))
    return curves, clusters


def _extra_title(table: Table) -> tuple[str, str]:
    """The heading and note of an extra table: per-category metrics or task-representation clusters."""
    if any(c.split.startswith(PER_CATEGORY) for c in table.columns):
        return f"{table.headline} per category", CATEGORY_NOTE
    return "Task representations by category", CLUSTER_NOTE


def _markdown_extras(curves: list[CurveSet], clusters: list[Table]) -> list[str]:
    lines = []
    for cs in curves:
        title = markdown_escape(cs.title)
        lines += ["", f"### {title}", "", f"![{title}]({svg_name(cs)})", "", markdown_curve_table(cs), "",
                  CURVE_NOTES.get(cs.curve, "")]
    for table in clusters:
        title, note = _extra_title(table)
        lines += ["", f"### {markdown_escape(title)}", "", markdown_table(table), "", note]
    return lines


def csv_name(table: Table) -> str:
    """``<dataset>-<preset>.csv`` (a ``train->test`` table: ``<train>-on-<test>-<preset>.csv``, as the
    run folders are named); raises ValueError for names that are not safe file names."""
    dataset = table.dataset.replace("->", "-on-")
    for name in (dataset, table.preset):
        if not _SAFE_NAME.fullmatch(name):
            raise ValueError(f"{name!r} cannot be part of a file name (letters, digits, '.', '_', '+', '-')")
    return f"{dataset}-{table.preset}.csv"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _summary(table: Table) -> str:
    seeds = ", ".join(str(s) for s in table.seeds)
    return (f"{_plural(table.n_records, 'record')} from {_plural(len(table.rows), 'method')}; "
            f"{'seed' if len(table.seeds) == 1 else 'seeds'} {seeds}.")


def _provenance(table: Table) -> list[tuple[str, str]]:
    """(what, value) pairs under each table heading, unescaped."""
    recipe = f"{table.recipe} v{table.recipe_version}"
    if table.variant:
        recipe += f", variant {table.variant}"
    headline = next((c.label for c in table.columns if c.metric == table.headline), table.headline)
    facts = [("fingerprint", table.fingerprint[:FINGERPRINT_PREFIX])]
    if table.test_fingerprint:
        facts.append(("test fingerprint", table.test_fingerprint[:FINGERPRINT_PREFIX]))
    facts += [("recipe", recipe), ("headline", headline)]
    if table.eval_draws > 1:
        facts.append(("test draws per task", str(table.eval_draws)))
    return facts


def readme_text(tables: list[Table], curves: dict | None = None, clusters: dict | None = None) -> str:
    curves, clusters = curves or {}, clusters or {}
    lines = ["# mvsuite leaderboard", "",
             "Built by `mvbench report` from result records; edit the records, not this file.", "", LEGEND]
    if not tables:
        lines += ["", "No records yet."]
    for table in tables:
        facts = " · ".join(f"{what} `{value}`" if what.endswith("fingerprint")
                           else f"{what} {markdown_escape(value)}" for what, value in _provenance(table))
        lines += ["", f"## {markdown_escape(table.dataset)} · {markdown_escape(table.preset)}", "",
                  f"{facts} · [CSV]({csv_name(table)})", "", markdown_table(table), "", _summary(table)]
        key = (table.dataset, table.preset)
        lines += _markdown_extras(curves.get(key, []), clusters.get(key, []))
    total = sum(t.n_records for t in tables)
    lines += ["", "---", "", f"{_plural(total, 'record')} in {_plural(len(tables), 'table')}."]
    return "\n".join(lines) + "\n"


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _html_table(table: Table) -> list[str]:
    out = ["<table>", "<thead>", "<tr><th rowspan=\"2\">Method</th><th rowspan=\"2\">n</th>"]
    for split in dict.fromkeys(c.split for c in table.columns):
        span = sum(1 for c in table.columns if c.split == split)
        short = EVAL_SPLITS.get(split, "task representations")
        out[-1] += f"<th colspan=\"{span}\" title=\"{_e(split)}\">{_e(short)}</th>"
    out[-1] += "</tr>"
    out.append("<tr>" + "".join(f"<th>{_e(c.label)} {'↑' if c.higher_is_better else '↓'}</th>"
                                for c in table.columns) + "</tr>")
    out += ["</thead>", "<tbody>"]
    best = [table.best(j) for j in range(len(table.columns))]
    for i, row in enumerate(table.rows):
        cells = [f"<th scope=\"row\" title=\"version {_e(row.method_version)}\">{_e(row.name)}</th>",
                 f"<td>{row.n}</td>"]
        for j in range(len(table.columns)):
            text = _e(table.cell_text(i, j))
            cells.append(f"<td><strong>{text}</strong></td>" if i in best[j] else f"<td>{text}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out += ["</tbody>", "</table>"]
    return out


_STYLE = ("body{font-family:system-ui,sans-serif;max-width:72rem;margin:2rem auto;padding:0 1rem}"
          "table{border-collapse:collapse;margin:1rem 0}"
          "th,td{padding:.3rem .7rem;border-bottom:1px solid #ccc}"
          "td{text-align:right;font-variant-numeric:tabular-nums}tbody th{text-align:left;font-weight:normal}"
          "code{font-size:.9em}")


def _html_extras(curves: list[CurveSet], clusters: list[Table]) -> list[str]:
    out = []
    for cs in curves:
        out += [f"<h3>{_e(cs.title)}</h3>", f"<img src=\"{_e(svg_name(cs))}\" alt=\"{_e(cs.title)}\">",
                *html_curve_table(cs), f"<p>{_e(CURVE_NOTES.get(cs.curve, ''))}</p>"]
    for table in clusters:
        title, note = _extra_title(table)
        out += [f"<h3>{_e(title)}</h3>", *_html_table(table), f"<p>{_e(note)}</p>"]
    return out


def html_page(tables: list[Table], curves: dict | None = None, clusters: dict | None = None) -> str:
    curves, clusters = curves or {}, clusters or {}
    legend = _e(LEGEND)
    for split in EVAL_SPLITS:
        legend = legend.replace(f"`{split}`", f"<code>{split}</code>")
    out = ["<!doctype html>", "<html lang=\"en\">", "<head>", "<meta charset=\"utf-8\">",
           "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">",
           "<title>mvsuite leaderboard</title>", f"<style>{_STYLE}</style>", "</head>", "<body>",
           "<h1>mvsuite leaderboard</h1>", f"<p>{legend}</p>"]
    if not tables:
        out.append("<p>No records yet.</p>")
    for table in tables:
        facts = " · ".join(f"{_e(what)} <code>{_e(value)}</code>" if what.endswith("fingerprint")
                           else f"{_e(what)} {_e(value)}" for what, value in _provenance(table))
        name = csv_name(table)
        out += ["<section>", f"<h2>{_e(table.dataset)} · {_e(table.preset)}</h2>",
                f"<p>{facts} · <a href=\"{_e(name)}\">CSV</a></p>", *_html_table(table),
                f"<p>{_e(_summary(table))}</p>",
                *_html_extras(curves.get((table.dataset, table.preset), []),
                              clusters.get((table.dataset, table.preset), [])), "</section>"]
    total = sum(t.n_records for t in tables)
    out += [f"<footer><p>{_plural(total, 'record')} in {_plural(len(tables), 'table')}.</p></footer>",
            "</body>", "</html>"]
    return "\n".join(out) + "\n"


def write_report(records: Iterable[ResultRecord], out_dir: str | Path) -> list[str]:
    """Write README.md, one ``<dataset>-<preset>.csv`` per table, one ``<dataset>-<preset>-<curve>.svg``
    per curve set and index.html; returns their paths.

    Every file's content is built before the first is written, and each is written atomically.
    Files of tables that no longer exist are left alone.
    """
    records = list(records)
    tables = build_tables(records)
    curves, clusters = _extras(records)
    out = Path(out_dir)
    files: dict[str, str] = {"README.md": readme_text(tables, curves, clusters)}
    for table in tables:
        name = csv_name(table)
        if name in files:
            raise ValueError(f"two tables would both be written to {name}")
        files[name] = csv_text(table)
    for cs in (c for group in curves.values() for c in group):
        name = svg_name(cs)
        if not _SAFE_NAME.fullmatch(name) or name in files:
            raise ValueError(f"cannot write the plot {name!r}")
        files[name] = svg_plot(cs)
    files["index.html"] = html_page(tables, curves, clusters)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in files.items():
        write_atomic(out / name, text)
        written.append(str(out / name))
    return written
