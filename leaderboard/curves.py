"""Curves of the report: a metric against a quantity (the context size, the training step), averaged
over seeds.

One `CurveSet` per (dataset, preset, curve name): a line per (table row, split), its value
at each x the mean over the seeds that have it. Rendered as a Markdown table (x down, lines
across, the thesis' Fig. 3.2 as numbers) and as an SVG line plot (IC solid, CC dashed, one colour
per row), written by hand: the leaderboard uses the standard library only.
"""

from __future__ import annotations

import html
import math
import statistics
from collections.abc import Iterable
from dataclasses import dataclass

from leaderboard.metrics import METRICS
from leaderboard.records import ResultRecord
from leaderboard.tables import EVAL_SPLITS, MISSING, fixed, markdown_escape, row_name

# curve name -> axis label: the context size (Fig. 3.2) and the validation score during training
QUANTITIES = {"context_size": "context size K", "validation": "training step"}
# curve name -> the plot's x axis, with its unit
X_AXES = {"context_size": "context size K (images per task)", "validation": "training step (optimiser steps)"}
UNITS = {"metres": "m", "pixels": "px", "degrees": "°", "decibels": "dB", "nats": "nats",
         "fraction": "fraction", "score": "unitless"}
SPLIT_NAMES = {**EVAL_SPLITS, "val_ic": "val IC"}  # a line's split in its name
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22")


@dataclass(frozen=True)
class Line:
    row: str  # the table row (method and variant)
    split: str
    values: tuple[float | None, ...]  # one per x of the set; None where no seed has it
    n: int  # seeds behind the line

    @property
    def name(self) -> str:
        return f"{self.row} · {SPLIT_NAMES.get(self.split, self.split)}"


@dataclass(frozen=True)
class CurveSet:
    dataset: str
    preset: str
    curve: str
    metric: str
    label: str  # the metric's
    higher_is_better: bool
    x: tuple[int, ...]
    lines: tuple[Line, ...]

    @property
    def title(self) -> str:
        return f"{self.label} against {QUANTITIES.get(self.curve, self.curve)}"


def build_curves(records: Iterable[ResultRecord]) -> list[CurveSet]:
    """Curve sets sorted by (dataset, preset, curve); lines by row, then IC before CC."""
    groups: dict[tuple[str, str, str, str], list[ResultRecord]] = {}
    for record in records:
        for curve, spec in record.curves.items():
            groups.setdefault((record.dataset, record.preset, curve, spec["metric"]), []).append(record)
    return [_curve_set(key, rs) for key, rs in sorted(groups.items())]


def _curve_set(key: tuple[str, str, str, str], records: list[ResultRecord]) -> CurveSet:
    dataset, preset, curve, metric = key
    x = tuple(sorted({v for r in records for v in r.curves[curve]["x"]}))
    order = list(EVAL_SPLITS)
    series: dict[tuple[str, int, str], list[dict[int, float]]] = {}
    for r in records:
        spec = r.curves[curve]
        for split, values in spec["splits"].items():
            rank = order.index(split) if split in order else len(order)
            points = dict(zip(spec["x"], values, strict=True))
            series.setdefault((row_name(r), rank, split), []).append(points)
    lines = []
    for (row, _, split), runs in sorted(series.items()):
        means = []
        for point in x:
            at = [run[point] for run in runs if point in run]
            means.append(statistics.fmean(at) if at else None)
        lines.append(Line(row, split, tuple(means), len(runs)))
    info = next(r.metric_info[metric] for r in records if metric in r.metric_info)
    return CurveSet(dataset, preset, curve, metric, info["label"], info["higher_is_better"], x, tuple(lines))


def _decimals(cs: CurveSet) -> int:
    values = [abs(v) for line in cs.lines for v in line.values if v is not None and v != 0]
    return min(6, max(2, 2 - math.floor(math.log10(max(values))))) if values else 2


def _text(value: float | None, decimals: int) -> str:
    return MISSING if value is None else fixed(value, decimals)


def table_rows(cs: CurveSet) -> tuple[list[str], list[list[str]]]:
    """(header, rows) of the curve table, unescaped: x down, one column per line."""
    d = _decimals(cs)
    header = [QUANTITIES.get(cs.curve, cs.curve)] + [f"{line.name} (n={line.n})" for line in cs.lines]
    rows = [[str(point)] + [_text(line.values[i], d) for line in cs.lines] for i, point in enumerate(cs.x)]
    return header, rows


def markdown_curve_table(cs: CurveSet) -> str:
    header, rows = table_rows(cs)
    lines = ["| " + " | ".join(markdown_escape(h) for h in header) + " |",
             "| " + " | ".join([":---"] + ["---:"] * (len(header) - 1)) + " |"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def html_curve_table(cs: CurveSet) -> list[str]:
    header, rows = table_rows(cs)
    e = html.escape
    out = ["<table>", "<thead><tr>" + "".join(f"<th>{e(h)}</th>" for h in header) + "</tr></thead>",
           "<tbody>"]
    out += [f"<tr><th scope=\"row\">{e(r[0])}</th>" + "".join(f"<td>{e(c)}</td>" for c in r[1:]) + "</tr>"
            for r in rows]
    return out + ["</tbody>", "</table>"]


def svg_name(cs: CurveSet) -> str:
    return f"{cs.dataset}-{cs.preset}-{cs.curve.replace('_', '-')}.svg"


def _ticks(low: float, high: float, count: int = 5) -> list[float]:
    """About ``count`` round values covering [low, high] (steps of 1, 2 or 5 times a power of ten)."""
    if high <= low:
        return [low]
    raw = (high - low) / count
    power = 10 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1, 2, 5, 10) if m * power >= raw)
    first = math.ceil(low / step - 1e-9)
    return [k * step for k in range(first, math.floor(high / step + 1e-9) + 1)]


def y_axis(cs: CurveSet) -> str:
    """The metric's label with its unit (`leaderboard.metrics`), unless the label ends in one."""
    metric = METRICS.get(cs.metric)
    if metric is None or cs.label.endswith(")"):
        return cs.label
    return f"{cs.label} ({UNITS.get(metric.unit, metric.unit)})"


def svg_plot(cs: CurveSet, width: int = 720) -> str:
    """The curve set as a standalone SVG line plot (deterministic text); taller with many lines."""
    left, right, top, bottom = 64, 250, 36, 48
    height = max(420, top + 20 + 18 * len(cs.lines) + bottom)
    plot_w, plot_h = width - left - right, height - top - bottom
    values = [v for line in cs.lines for v in line.values if v is not None]
    lo, hi = (min(values), max(values)) if values else (0.0, 1.0)
    pad = (hi - lo) * 0.05 or abs(hi) * 0.05 or 1.0
    lo, hi = lo - pad, hi + pad
    x0, x1 = (cs.x[0], cs.x[-1]) if cs.x[0] != cs.x[-1] else (cs.x[0] - 1, cs.x[0] + 1)

    def px(x: float) -> float:
        return left + (x - x0) / (x1 - x0) * plot_w

    def py(y: float) -> float:
        return top + (hi - y) / (hi - lo) * plot_h

    e = html.escape
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{left}" y="20" font-size="14">{e(cs.dataset)} · {e(cs.preset)}: {e(cs.title)}</text>',
           f'<rect x="{left}" y="{top}" width="{plot_w}" height="{plot_h}" fill="none" stroke="#444"/>']
    d = _decimals(cs)
    for tick in _ticks(lo, hi):
        y = py(tick)
        out.append(f'<line x1="{left}" y1="{y:.1f}" x2="{left + plot_w}" y2="{y:.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{left - 6}" y="{y + 4:.1f}" text-anchor="end">{fixed(tick, d)}</text>')
    for tick in sorted({cs.x[0], *_ticks(x0, x1)}):
        if float(tick).is_integer() and x0 <= tick <= x1:
            x = px(tick)
            out.append(f'<line x1="{x:.1f}" y1="{top + plot_h}" x2="{x:.1f}" y2="{top + plot_h + 4}" '
                       f'stroke="#444"/>')
            out.append(f'<text x="{x:.1f}" y="{top + plot_h + 18}" text-anchor="middle">{int(tick)}</text>')
    out.append(f'<text x="{left + plot_w / 2:.1f}" y="{height - 10}" text-anchor="middle">'
               f'{e(X_AXES.get(cs.curve, cs.curve))}</text>')
    out.append(f'<text x="16" y="{top + plot_h / 2:.1f}" text-anchor="middle" '
               f'transform="rotate(-90 16 {top + plot_h / 2:.1f})">{e(y_axis(cs))} '
               f'{"↑" if cs.higher_is_better else "↓"}</text>')
    rows = list(dict.fromkeys(line.row for line in cs.lines))
    for i, line in enumerate(cs.lines):
        colour = PALETTE[rows.index(line.row) % len(PALETTE)]
        dash = ' stroke-dasharray="6 4"' if line.split == "test_cc" else ""
        points = [(px(x), py(v)) for x, v in zip(cs.x, line.values, strict=True) if v is not None]
        if len(points) > 1:
            path = " ".join(f"{a:.1f},{b:.1f}" for a, b in points)
            out.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-width="2"{dash}/>')
        out += [f'<circle cx="{a:.1f}" cy="{b:.1f}" r="2.5" fill="{colour}"/>' for a, b in points]
        ly = top + 10 + 18 * i
        lx = left + plot_w + 14
        out.append(f'<line x1="{lx}" y1="{ly}" x2="{lx + 24}" y2="{ly}" stroke="{colour}" '
                   f'stroke-width="2"{dash}/>')
        out.append(f'<text x="{lx + 30}" y="{ly + 4}">{e(line.name)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"
