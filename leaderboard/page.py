"""The published report: ``README.md`` with the tables, a CSV per table beside it, ``index.html``.

Under each dataset's table, where records carry them: the curves, the headline against context size
and against training step (a table and an SVG plot beside it each, `leaderboard.curves`), the
headline per category and the clustering scores of the task representations
(`leaderboard.tables.build_category_tables`, `build_clustering_tables`).

Both pages open with navigation by thesis chapter (its write-up linked) and dataset. Each row of a
main table shows the thesis' number where it has one (`leaderboard.thesis`), whether the row is
self-reported or re-scored, the code commit and data fingerprint of its records, links to the record
files and, under the table, the command that reproduces it (`leaderboard.commands`). Text from a
record is escaped for where it goes: Markdown gets a backslash before markup characters and reads
as plain text, HTML gets entities; the HTML tables sort by any column with a few lines of inline
JavaScript (no download, so the folder works offline).

Output is a pure function of the records (no dates, no paths of the machine that built it), so
rebuilding from the same records gives the same bytes, and every file is written atomically.
"""

from __future__ import annotations

import html
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from urllib.parse import quote

from leaderboard.commands import command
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
    BOLD_RULE,
    EVAL_SPLITS,
    MISSING,
    PER_CATEGORY,
    Row,
    Table,
    build_category_tables,
    build_clustering_tables,
    build_tables,
    csv_text,
    markdown_escape,
)
from leaderboard.thesis import about, chapter_of, chapters, thesis_number

_SAFE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+-]*")
FINGERPRINT_PREFIX = 12
COMMIT_PREFIX = 7

LEGEND = ("Mean ± sample standard deviation (n − 1) over seeds, the mean alone where one seed gives no "
          "spread; n is the number of seeds; rows are sorted by the headline, best first (↑ higher is "
          f"better, ↓ lower is better). Bold: {BOLD_RULE}. Each column has one number format, with the "
          "decimals of one significant digit of its smallest spread. IC: `test_ic`, unseen objects of the "
          "training categories; CC: `test_cc`, unseen categories. A row marked (floor) predicts without "
          "learning from the images (the context mean). Scoring: self-reported is `mvbench run`'s own "
          "evaluation, re-scored a submission that `mvbench submit` scored against the pinned data.")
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
# the columns after the metrics of a main table
EXTRA_HEADINGS = ("Thesis", "Scoring", "Commit", "Data", "Records")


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


def csv_name(table: Table) -> str:
    """``<dataset>-<preset>.csv`` (a ``train->test`` table: ``<train>-on-<test>-<preset>.csv``, as the
    run folders are named); raises ValueError for names that are not safe file names."""
    return f"{table_id(table)}.csv"


def table_id(table: Table) -> str:
    """``<dataset>-<preset>``: the CSV's name and the HTML anchor of the table."""
    dataset = table.dataset.replace("->", "-on-")
    for name in (dataset, table.preset):
        if not _SAFE_NAME.fullmatch(name):
            raise ValueError(f"{name!r} cannot be part of a file name (letters, digits, '.', '_', '+', '-')")
    return f"{dataset}-{table.preset}"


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


# --- what a row shows besides its numbers (unescaped) ---------------------------------------------

def _row_name(row: Row) -> str:
    return f"{row.name} (floor)" if row.floor else row.name


def _thesis_text(table: Table, row: Row) -> tuple[str, str]:
    """(cell text, its source) of the thesis' number for the row, or the missing mark."""
    number = thesis_number(table.dataset, row.name)
    if number is None:
        return MISSING, ""
    return number.text, f"{number.source}; {number.metric}"


def _scoring(row: Row) -> str:
    return "re-scored" if row.submitted else "self-reported"


def _commits(row: Row) -> str:
    return ", ".join(c[:COMMIT_PREFIX] for c in row.commits) or MISSING


def _data(table: Table, row: Row) -> str:
    prints = sorted({r.fingerprint[:FINGERPRINT_PREFIX] for r in row.records}) or [table.fingerprint[:12]]
    return ", ".join(prints)


def _record_links(row: Row, links: dict[int, str]) -> list[tuple[str, str]]:
    """(seed, link) of each record of the row that has a file."""
    return [(str(r.seed), links[id(r)]) for r in row.records if links.get(id(r))]


def _url(link: str) -> str:
    return quote(link.replace("\\", "/"), safe="/,=+-._~@")


def _command(row: Row, links: dict[int, str]) -> str:
    return command(row.records, [links.get(id(r)) for r in row.records])


def slug(text: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation but - and _ dropped, spaces -."""
    kept = "".join(ch for ch in text.lower() if ch.isalnum() or ch in " -_")
    return kept.replace(" ", "-")


def _heading(table: Table) -> str:
    return f"{table.dataset} · {table.preset}"


# --- Markdown ------------------------------------------------------------------------------------

def _code(text: str) -> str:
    """``text`` as a Markdown code span, whatever backticks it holds."""
    fence = "`" * (max((len(m) for m in re.findall(r"`+", text)), default=0) + 1)
    return f"{fence} {text} {fence}" if "`" in text else f"`{text}`"


def markdown_table(table: Table, links: dict[int, str] | None = None, main: bool = False) -> str:
    """The table as GitHub-flavoured Markdown (no trailing newline); a main table's rows with their
    thesis number, scoring, commit, data and record links."""
    links = links or {}
    header = ["Method", "n"] + [markdown_escape(c.heading) for c in table.columns]
    if main:
        header += ["Thesis (IC / CC)", *EXTRA_HEADINGS[1:]]
    align = [":---"] + ["---:"] * (len(table.columns) + 1) + [":---"] * (len(header) - len(table.columns) - 2)
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(align) + " |"]
    best = [table.best(j) for j in range(len(table.columns))]
    for i, row in enumerate(table.rows):
        cells = [markdown_escape(_row_name(row)), str(row.n)]
        for j in range(len(table.columns)):
            text = table.cell_text(i, j)
            cells.append(f"**{text}**" if i in best[j] else text)
        if main:
            records = " ".join(f"[{seed}]({_url(link)})" for seed, link in _record_links(row, links))
            cells += [markdown_escape(_thesis_text(table, row)[0]), _scoring(row), _commits(row),
                      f"`{_data(table, row)}`", records or MISSING]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _markdown_sources(table: Table, links: dict[int, str]) -> list[str]:
    """Under a main table: the thesis' sources and each row's command."""
    lines = ["", "Reproduce:", ""]
    lines += [f"- {markdown_escape(_row_name(row))}: {_code(_command(row, links))}" for row in table.rows]
    sources = [(row, _thesis_text(table, row)[1]) for row in table.rows]
    cited = [f"{markdown_escape(row.name)}: {markdown_escape(source)}" for row, source in sources if source]
    if cited:
        lines += ["", "Thesis: " + "; ".join(cited) + "."]
    return lines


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


def _chapter_groups(tables: list[Table]) -> list[tuple[str, str | None, list[Table]]]:
    """(title, write-up page, tables) per thesis chapter in order, then the tables of no chapter."""
    groups = []
    for chapter in chapters():
        having = [t for t in tables if chapter_of(t.dataset) == chapter]
        if having:
            groups.append((chapter.title, chapter.page, having))
    rest = [t for t in tables if chapter_of(t.dataset) is None]
    if rest:
        groups.append(("Other benchmarks", None, rest))
    return groups


def _markdown_nav(tables: list[Table]) -> list[str]:
    lines = []
    for title, page, having in _chapter_groups(tables):
        write_up = f" ([write-up]({page}))" if page else ""
        entries = ", ".join(f"[{markdown_escape(_heading(t))}](#{slug(_heading(t))})" for t in having)
        lines.append(f"- {markdown_escape(title)}{write_up}: {entries}")
    return lines


def readme_text(tables: list[Table], curves: dict | None = None, clusters: dict | None = None,
                links: dict[int, str] | None = None) -> str:
    curves, clusters, links = curves or {}, clusters or {}, links or {}
    lines = ["# mvsuite leaderboard", "",
             "Built by `mvbench report` from result records; edit the records, not this file. "
             "The same tables, sortable, in [index.html](index.html).", "", LEGEND, "",
             f"Thesis column: {markdown_escape(about())}"]
    if not tables:
        lines += ["", "No records yet."]
    else:
        lines += ["", *_markdown_nav(tables)]
    for table in tables:
        facts = " · ".join(f"{what} `{value}`" if what.endswith("fingerprint")
                           else f"{what} {markdown_escape(value)}" for what, value in _provenance(table))
        lines += ["", f"## {markdown_escape(_heading(table))}", "",
                  f"{facts} · [CSV]({csv_name(table)})", "", markdown_table(table, links, main=True), "",
                  _summary(table), *_markdown_sources(table, links)]
        key = (table.dataset, table.preset)
        lines += _markdown_extras(curves.get(key, []), clusters.get(key, []))
    total = sum(t.n_records for t in tables)
    lines += ["", "---", "", f"{_plural(total, 'record')} in {_plural(len(tables), 'table')}."]
    return "\n".join(lines) + "\n"


# --- HTML ------------------------------------------------------------------------------------------

def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _sort_value(table: Table, i: int, j: int) -> str:
    cell = table.rows[i].cells[j]
    return "" if cell is None else repr(cell.mean)


def _td(inner: str, sort: str, title: str = "", text: bool = False) -> str:
    """A cell: ``inner`` is HTML already, ``sort`` (its sort key) and ``title`` are text; a text cell
    is left-aligned."""
    cls = " class=\"text\"" if text else ""
    tip = f" title=\"{_e(title)}\"" if title else ""
    return f"<td{cls} data-sort=\"{_e(sort)}\"{tip}>{inner}</td>"


def _sort_button(text: str, col: int) -> str:
    return f"<button type=\"button\" data-col=\"{col}\">{text}</button>"


def _html_table(table: Table, links: dict[int, str] | None = None, main: bool = False) -> list[str]:
    links = links or {}
    first_metric = 2  # the name and n cells come first
    order = table.sort_column
    out = [f"<table class=\"board\" data-sort-col=\"{'' if order is None else order + first_metric}\">",
           "<thead>", f"<tr><th rowspan=\"2\">{_sort_button('Method', 0)}</th>"
                      f"<th rowspan=\"2\">{_sort_button('n', 1)}</th>"]
    for split in dict.fromkeys(c.split for c in table.columns):
        span = sum(1 for c in table.columns if c.split == split)
        short = EVAL_SPLITS.get(split.removeprefix(PER_CATEGORY), "task representations")
        out[-1] += f"<th colspan=\"{span}\" title=\"{_e(split)}\">{_e(short)}</th>"
    extra = ["Thesis (IC / CC)", *EXTRA_HEADINGS[1:]] if main else []
    out[-1] += "".join(f"<th rowspan=\"2\">{_sort_button(_e(h), first_metric + len(table.columns) + k)}</th>"
                       for k, h in enumerate(extra)) + "</tr>"
    heads = []
    for j, c in enumerate(table.columns):
        direction = "descending" if c.higher_is_better else "ascending"
        sort = f" aria-sort=\"{direction}\"" if j == order else ""
        better = "higher" if c.higher_is_better else "lower"
        label = _e(c.label) + (" ↑" if c.higher_is_better else " ↓")
        heads.append(f"<th{sort} data-better=\"{better}\">{_sort_button(label, first_metric + j)}</th>")
    out += ["<tr>" + "".join(heads) + "</tr>", "</thead>", "<tbody>"]
    best = [table.best(j) for j in range(len(table.columns))]
    for i, row in enumerate(table.rows):
        kind = " class=\"floor\"" if row.floor else ""
        name = _e(_row_name(row))
        version = _e(row.method_version)
        cells = [f"<th scope=\"row\" data-sort=\"{name}\" title=\"version {version}\">{name}</th>",
                 _td(str(row.n), str(row.n))]
        for j in range(len(table.columns)):
            text = _e(table.cell_text(i, j))
            cells.append(_td(f"<strong>{text}</strong>" if i in best[j] else text, _sort_value(table, i, j)))
        if main:
            thesis, source = _thesis_text(table, row)
            records = " ".join(f"<a href=\"{_e(_url(link))}\">seed {_e(seed)}</a>"
                               for seed, link in _record_links(row, links)) or MISSING
            commits, data = _commits(row), _data(table, row)
            scoring = _scoring(row)
            cells += [_td(_e(thesis), thesis, source, text=True), _td(scoring, scoring, text=True),
                      _td(f"<code>{_e(commits)}</code>", commits, text=True),
                      _td(f"<code>{_e(data)}</code>", data, text=True), _td(records, str(row.n), text=True)]
        out.append(f"<tr{kind}>" + "".join(cells) + "</tr>")
    out += ["</tbody>", "</table>"]
    return out


def _html_sources(table: Table, links: dict[int, str]) -> list[str]:
    items = [f"<li>{_e(_row_name(row))}: <code>{_e(_command(row, links))}</code></li>" for row in table.rows]
    out = ["<details><summary>Reproduce each row</summary>", "<ul>", *items, "</ul>", "</details>"]
    cited = [f"{_e(row.name)}: {_e(source)}" for row in table.rows if (source := _thesis_text(table, row)[1])]
    if cited:
        out.append(f"<p class=\"note\">Thesis: {'; '.join(cited)}.</p>")
    return out


_STYLE = ("body{font-family:system-ui,sans-serif;max-width:80rem;margin:2rem auto;padding:0 1rem}"
          "table{border-collapse:collapse;margin:1rem 0;display:block;overflow-x:auto}"
          "th,td{padding:.3rem .6rem;border-bottom:1px solid #ccc;white-space:nowrap}"
          "td{text-align:right;font-variant-numeric:tabular-nums}td.text{text-align:left}"
          "tbody th{text-align:left;font-weight:normal}tr.floor{color:#555;font-style:italic}"
          "thead button{font:inherit;font-weight:bold;border:0;background:none;cursor:pointer;padding:0}"
          "th[aria-sort=ascending] button::after{content:' ▴'}"
          "th[aria-sort=descending] button::after{content:' ▾'}"
          "nav ul{padding-left:1.2rem}code{font-size:.9em}.note{color:#444;font-size:.9em}"
          "img{max-width:100%}")

# Sorts a table by the column whose header button is clicked (again: the other way); each cell's
# data-sort holds its value, numbers compare as numbers, empty cells stay last.
_SCRIPT = """
document.querySelectorAll("table.board").forEach(function (table) {
  table.querySelectorAll("thead button[data-col]").forEach(function (button) {
    button.addEventListener("click", function () {
      var col = Number(button.dataset.col), th = button.parentNode;
      var up = th.getAttribute("aria-sort") !== "ascending";
      table.querySelectorAll("thead th[aria-sort]").forEach(function (h) { h.removeAttribute("aria-sort"); });
      th.setAttribute("aria-sort", up ? "ascending" : "descending");
      var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
      function key(row) { return row.cells[col].getAttribute("data-sort"); }
      rows.sort(function (a, b) {
        var x = key(a), y = key(b);
        if (x === "" || y === "") { return (x === "") - (y === ""); }
        var nx = Number(x), ny = Number(y), order;
        order = isNaN(nx) || isNaN(ny) ? x.localeCompare(y) : nx - ny;
        return up ? order : -order;
      });
      rows.forEach(function (row) { body.appendChild(row); });
    });
  });
});
"""


def _html_extras(curves: list[CurveSet], clusters: list[Table]) -> list[str]:
    out = []
    for cs in curves:
        out += [f"<h3>{_e(cs.title)}</h3>", f"<img src=\"{_e(svg_name(cs))}\" alt=\"{_e(cs.title)}\">",
                *html_curve_table(cs), f"<p>{_e(CURVE_NOTES.get(cs.curve, ''))}</p>"]
    for table in clusters:
        title, note = _extra_title(table)
        out += [f"<h3>{_e(title)}</h3>", *_html_table(table), f"<p>{_e(note)}</p>"]
    return out


def _html_nav(tables: list[Table]) -> list[str]:
    out = ["<nav aria-label=\"benchmarks\">", "<ul>"]
    for title, page, having in _chapter_groups(tables):
        write_up = f" (<a href=\"{_e(page)}\">write-up</a>)" if page else ""
        entries = ", ".join(f"<a href=\"#{_e(table_id(t))}\">{_e(_heading(t))}</a>" for t in having)
        out.append(f"<li>{_e(title)}{write_up}: {entries}</li>")
    return out + ["</ul>", "</nav>"]


def html_page(tables: list[Table], curves: dict | None = None, clusters: dict | None = None,
              links: dict[int, str] | None = None) -> str:
    curves, clusters, links = curves or {}, clusters or {}, links or {}
    legend = _e(LEGEND)
    for split in EVAL_SPLITS:
        legend = legend.replace(f"`{split}`", f"<code>{split}</code>")
    for name in ("mvbench run", "mvbench submit"):
        legend = legend.replace(f"`{name}`", f"<code>{name}</code>")
    out = ["<!doctype html>", "<html lang=\"en\">", "<head>", "<meta charset=\"utf-8\">",
           "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">",
           "<title>mvsuite leaderboard</title>", f"<style>{_STYLE}</style>", "</head>", "<body>",
           "<h1>mvsuite leaderboard</h1>", f"<p>{legend} Click a column's heading to sort by it.</p>",
           f"<p class=\"note\">Thesis column: {_e(about())}</p>"]
    if not tables:
        out.append("<p>No records yet.</p>")
    else:
        out += _html_nav(tables)
    for table in tables:
        facts = " · ".join(f"{_e(what)} <code>{_e(value)}</code>" if what.endswith("fingerprint")
                           else f"{_e(what)} {_e(value)}" for what, value in _provenance(table))
        name = csv_name(table)
        out += [f"<section id=\"{_e(table_id(table))}\">", f"<h2>{_e(_heading(table))}</h2>",
                f"<p>{facts} · <a href=\"{_e(name)}\">CSV</a></p>", *_html_table(table, links, main=True),
                f"<p>{_e(_summary(table))}</p>", *_html_sources(table, links),
                *_html_extras(curves.get((table.dataset, table.preset), []),
                              clusters.get((table.dataset, table.preset), [])), "</section>"]
    total = sum(t.n_records for t in tables)
    out += [f"<footer><p>{_plural(total, 'record')} in {_plural(len(tables), 'table')}.</p></footer>",
            f"<script>{_SCRIPT}</script>", "</body>", "</html>"]
    return "\n".join(out) + "\n"


def write_report(records: Iterable[ResultRecord], out_dir: str | Path,
                 links: Sequence[str | None] | None = None) -> list[str]:
    """Write README.md, one ``<dataset>-<preset>.csv`` per table, one ``<dataset>-<preset>-<curve>.svg``
    per curve set and index.html; returns their paths. ``links``, one per record where given: the
    record's file, relative to ``out_dir`` (as the pages link it).

    Every file's content is built before the first is written, and each is written atomically.
    Files of tables that no longer exist are left alone.
    """
    records = list(records)
    if links is not None and len(links) != len(records):
        raise ValueError(f"{len(links)} links for {len(records)} records")
    by_record = {id(r): link for r, link in zip(records, links or [], strict=False) if link}
    tables = build_tables(records)
    curves, clusters = _extras(records)
    out = Path(out_dir)
    files: dict[str, str] = {"README.md": readme_text(tables, curves, clusters, by_record)}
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
    files["index.html"] = html_page(tables, curves, clusters, by_record)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in files.items():
        write_atomic(out / name, text)
        written.append(str(out / name))
    return written
