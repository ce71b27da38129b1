"""The tables of ``leaderboard/chapter5.md``, over every seed published: each cell is the mean ±
sample standard deviation (n − 1) over the seeds of that configuration and set, the mean alone for
one seed.

    .venv/bin/python scripts/chapter5_tables.py [--results DIR] [--preset small] [--costs SEED]

Prints four Markdown tables: the Table 5.1/5.4 rows beside the thesis' numbers, the Fig. 5.5 curves
(references and adaptation iterations), the full method seed by seed (with the query ARI of its
base segmentor and the step it was selected at) and Table 5.2's rows on ``fewshot-toy`` (FewSOL's
place); with ``--costs SEED``, that seed's evaluation
seconds and latency per configuration instead (``benchmarks/PERF.md``'s). Reads the records of DIR
(default ``leaderboard/results``) with `leaderboard.records` (a malformed one is an error, exit 2)
and the thesis' numbers from `leaderboard.thesis`.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from collections import defaultdict
from pathlib import Path

from leaderboard.records import RecordError, ResultRecord, load_record
from leaderboard.thesis import thesis_number

SETS = ("fewshot-pbr", "fewshot-occlusion")
TOY = "fewshot-toy"
TOY_ROWS = ("gen6d-like (GT diameter)", "sa6d (no-rfm)", "sa6d", "sa6d (GT masks)")
TOY_METRICS = {"add_acc_0.1": "ADD-0.1d", "add_acc_0.3": "ADD-0.3d", "add_s_acc_0.1": "ADD-S-0.1d",
               "add_s_acc_0.3": "ADD-S-0.3d"}  # Table 5.2's columns
SPLITS = ("test_ic", "test_cc")
HEADLINE = "add_or_add_s_acc_0.1"
TABLE_ROWS = ("sa6d", "sa6d (references=64, selection=fps)", "sa6d (icp-only)", "sa6d (no-rpm)",
              "sa6d (no-rfm)", "sa6d (GT masks)", "sa6d (GT masks, references=64, selection=fps)",
              "sa6d (no-rfm, GT masks)", "gen6d-like (GT diameter)",
              "gen6d-like (GT diameter, references=64, selection=fps)", "gen6d-like (d=0.1 m)",
              "gen6d-like (d=0.5 m)", "sa6d (min_views=6, references=64, selection=fps)",
              "sa6d (positive=nearest)")
CURVE_ROWS = (("5 random references", "sa6d (references=5)"), ("10", "sa6d (references=10)"),
              ("20 (the default)", "sa6d"), ("40", "sa6d (references=40)"),
              ("64 farthest-point", "sa6d (references=64, selection=fps)"),
              ("64 farthest-point, `min_views=6`", "sa6d (min_views=6, references=64, selection=fps)"),
              ("0 adaptation iterations (20 references)", "sa6d (max_iterations=0)"),
              ("10", "sa6d (max_iterations=10)"), ("30 (the default)", "sa6d"),
              ("100", "sa6d (max_iterations=100)"))

Records = dict[tuple[str, str], dict[int, ResultRecord]]  # (label, dataset) -> seed -> record


def load(results: Path, preset: str) -> Records:
    records: Records = defaultdict(dict)
    for dataset in (*SETS, TOY):
        for path in sorted(results.glob(f"*--{dataset}-{preset}--seed-*.json")):
            try:
                record = load_record(path)
            except RecordError as exc:
                raise SystemExit(f"error: {path}: {exc}") from None
            records[(record.label or record.method, dataset)][record.seed] = record
    return records


def _values(runs: dict[int, ResultRecord], split: str, metric: str, scale: float) -> list[float]:
    return [r.metrics[split][metric] * scale for _, r in sorted(runs.items())
            if metric in r.metrics.get(split, {})]


def _headline(records: Records, label: str, dataset: str, split: str) -> str:
    """The ADD(-S)-0.1d cell (%) of one configuration, set and split."""
    return cell(_values(records.get((label, dataset), {}), split, HEADLINE, 100.0), 1)


def cell(values: list[float], decimals: int) -> str:
    if not values:
        return "–"
    mean = statistics.fmean(values)
    if len(values) == 1:
        return f"{mean:.{decimals}f}"
    return f"{mean:.{decimals}f} ± {statistics.stdev(values):.{decimals}f}"


def _pair(records: Records, label: str, split: str, metric: str, decimals: int) -> str:
    return ", ".join(cell(_values(records.get((label, d), {}), split, metric, 1.0), decimals) for d in SETS)


def _thesis(label: str, dataset: str) -> str:
    number = thesis_number(dataset, label)
    return "" if number is None or number.all is None else f"{100 * float(number.all):.0f}"


def _seeds(records: Records, label: str) -> str:
    seeds = [sorted(records.get((label, d), {})) for d in SETS]
    return "; ".join(",".join(map(str, s)) or "–" for s in seeds)


def main_table(records: Records) -> list[str]:
    lines = ["| configuration | pbr IC | pbr CC | occl. IC | occl. CC | thesis LM | thesis LMO "
             "| ADD(-S) m, IC (pbr, occl.) | s / query (pbr, occl.) | query ARI (pbr, occl.) "
             "| seeds (pbr; occl.) |",
             "| :--- |" + " ---: |" * 10]
    for label in TABLE_ROWS:
        accuracy = [_headline(records, label, d, s) for d in SETS for s in SPLITS]
        lines.append(f"| {label} | " + " | ".join(accuracy) + f" | {_thesis(label, SETS[0])} | "
                     f"{_thesis(label, SETS[1])} | {_pair(records, label, 'test_ic', 'add_or_add_s', 2)} | "
                     f"{_pair(records, label, 'test_ic', 'latency_s', 2)} | "
                     f"{_pair(records, label, 'test_ic', 'ari', 2)} | {_seeds(records, label)} |")
    return lines


def curve_table(records: Records) -> list[str]:
    lines = ["| SA6D, ADD(-S)-0.1d % (`test_ic` / `test_cc`) | pbr | occlusion | seeds (pbr; occl.) |",
             "| :--- | ---: | ---: | ---: |"]
    for name, label in CURVE_ROWS:
        cells = [" / ".join(_headline(records, label, d, s) for s in SPLITS) for d in SETS]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {_seeds(records, label)} |")
    return lines


def seed_table(records: Records) -> list[str]:
    lines = ["| SA6D by seed | pbr IC / CC % | occl. IC / CC % | query ARI (pbr; occl.) "
             "| segmentor selected at step (pbr; occl.) |", "| ---: | ---: | ---: | ---: | ---: |"]
    seeds = sorted({s for d in SETS for s in records.get(("sa6d", d), {})})
    for seed in seeds:
        runs = [records.get(("sa6d", d), {}).get(seed) for d in SETS]
        accuracy = [" / ".join("–" if r is None else f"{100 * r.metrics[s][HEADLINE]:.1f}" for s in SPLITS)
                    for r in runs]
        ari = "; ".join("–" if r is None or "ari" not in r.metrics["test_ic"]
                        else f"{r.metrics['test_ic']['ari']:.2f}" for r in runs)
        step = "; ".join("–" if r is None else _selected_step(r) for r in runs)
        lines.append(f"| {seed} | " + " | ".join(accuracy) + f" | {ari} | {step} |")
    return lines


def toy_table(records: Records) -> list[str]:
    """Table 5.2's columns (ADD and ADD-S at 0.1d and 0.3d, %) on ``fewshot-toy``, IC and CC, beside
    the thesis' FewSOL ADD-0.1d."""
    lines = ["| fewshot-toy, % | " + " | ".join(f"{n} IC / CC" for n in TOY_METRICS.values())
             + " | thesis FewSOL ADD-0.1d "
             "| ARI (IC) | seeds |", "| :--- |" + " ---: |" * 7]
    for label in TOY_ROWS:
        runs = records.get((label, TOY), {})
        cells = [" / ".join(cell(_values(runs, s, m, 100.0), 1) for s in SPLITS) for m in TOY_METRICS]
        seeds = ",".join(map(str, sorted(runs))) or "–"
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {_thesis(label, TOY)} | "
                     f"{cell(_values(runs, 'test_ic', 'ari', 1.0), 2)} | {seeds} |")
    return lines


def cost_table(records: Records, seed: int) -> list[str]:
    """``benchmarks/PERF.md``'s: each configuration's evaluation seconds and mean latency per
    ``test_ic`` query at one seed."""
    lines = [f"| configuration, seed {seed} | eval s (pbr / occlusion) "
             "| s / query, test_ic (pbr / occlusion) |",
             "| --- | ---: | ---: |"]
    for label in sorted({label for label, _ in records}):
        runs = [records.get((label, d), {}).get(seed) for d in SETS]
        if all(r is None for r in runs):
            continue
        seconds = " / ".join("–" if r is None else f"{r.eval_seconds:,.0f}" for r in runs)
        latency = " / ".join("–" if r is None else f"{r.metrics['test_ic']['latency_s']:.2f}" for r in runs)
        lines.append(f"| {label} | {seconds} | {latency} |")
    return lines


def _selected_step(record: ResultRecord) -> str:
    """The step the run's base segmentor was selected at: the run's own when it trained it, the
    cache's when it loaded it (``cached`` where a cache older than that record keeps none)."""
    config = record.config
    if not config.get("segmentor_cached"):
        return str(config.get("best_step"))
    step = config.get("segmentor_step")
    return f"{step} (cached)" if step is not None else "cached"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--results", type=Path, default=Path("leaderboard/results"))
    parser.add_argument("--preset", default="small")
    parser.add_argument("--costs", type=int, metavar="SEED", help="print that seed's cost table instead")
    args = parser.parse_args(argv)
    if not args.results.is_dir():
        print(f"error: {args.results}: no such folder", file=sys.stderr)
        return 2
    try:
        records = load(args.results, args.preset)
    except SystemExit as exc:
        print(exc, file=sys.stderr)
        return 2
    if not records:
        print(f"error: {args.results}: no few-shot records at {args.preset}", file=sys.stderr)
        return 2
    tables = ([cost_table(records, args.costs)] if args.costs is not None
              else [main_table(records), curve_table(records), seed_table(records), toy_table(records)])
    for table in tables:
        print("\n".join(table), end="\n\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
