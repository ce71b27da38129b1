"""``mvbench sweep SPEC``: check every run, say what is done, make the datasets, run the rest, report.

Every run is checked by `benchmarks.runner.prepare` (method, dataset, hyperparameters, study flags,
an existing record or checkpoint of another configuration) before anything is written, so a bad
spec is one line and exit 2 with nothing made. A run whose record is there (same steps and
hyperparameters) is skipped, as ``mvbench run --resume`` skips it, and so is one whose published
record is restored (`benchmarks.sweep.published`). The missing datasets are made here, one after the
other in the order the runs need them, before any run starts: no two workers ever make one.
"""

from __future__ import annotations

import argparse
import fnmatch
import sys
from collections.abc import Callable
from pathlib import Path

from benchmarks.runner import Interrupted, dataset_location, ensure_dataset, prepare
from benchmarks.sweep import published
from benchmarks.sweep.costs import cost_of
from benchmarks.sweep.schedule import SweepRun, run_all
from benchmarks.sweep.spec import Spec, expand, load_spec, run_id
from benchmarks.sweep.table import LiveTable
from generators.errors import UsageError
from generators.executor import check_executor, probe_ray


def plan(spec: Spec, threads: int | None = None, only: list[str] | None = None) -> list[SweepRun]:
    """The runs of ``spec`` (those matching a pattern of ``only``), each checked, in order."""
    runs: list[SweepRun] = []
    seen: set[str] = set()
    for cfg in expand(spec, threads):
        prepared = prepare(cfg, resume=True)
        rid = run_id(prepared.cfg)
        if rid in seen:
            raise UsageError(f"{spec.path}: the grid holds {rid} twice")
        seen.add(rid)
        runs.append(SweepRun(rid, prepared, "skipped" if prepared.done else "queued"))
    if only:
        runs = [r for r in runs if any(fnmatch.fnmatchcase(r.id, p) for p in only)]
        if not runs:
            raise UsageError(f"no run of {spec.path} matches --only {' '.join(only)} (runs are named "
                             "like cnp,aggregator=ca+da/shapenet1d-small/seed-0)")
    if spec.publish:
        for run in runs:
            if run.state == "queued" and published.restorable(spec.publish, run.prepared):
                run.state = "published"
    return runs


def _datasets(runs: list[SweepRun]) -> list[tuple]:
    """(benchmark dataset, preset) of every queued run, in the order the runs need them."""
    out = []
    for run in runs:
        p = run.prepared
        for bench in (p.bench, p.eval_bench):
            if run.state == "queued" and bench is not None and (bench, p.cfg.preset) not in out:
                out.append((bench, p.cfg.preset))
    return out


def _checkpoint_step(run: SweepRun) -> int:
    import torch

    last = run.prepared.cfg.checkpoint_dir() / "last.pt"
    return int(torch.load(last, weights_only=True)["state"]["step"]) if last.exists() else 0


def _minutes(seconds: float) -> str:
    return f"{seconds / 60:.0f} min" if seconds < 5400 else f"{seconds / 3600:.1f} h"


def dry_run(spec: Spec, runs: list[SweepRun]) -> None:
    from generators.card import CARD_FILE

    print(f"{spec.path}: {len(runs)} runs at {spec.preset}, records in {spec.out}"
          + (f", published in {spec.publish}/results" if spec.publish else ""))
    core_seconds, unknown, trained = 0.0, 0, set()
    for run in runs:
        p, estimate = run.prepared, ""
        state = {"skipped": "done", "published": "published"}.get(run.state, "to run")
        if run.state == "queued":
            start = _checkpoint_step(run)
            state = f"resume at {start}" if start else state
            cost = cost_of(p.cfg.method, p.cfg.dataset, p.cfg.preset)
            if cost is None:
                unknown, estimate = unknown + 1, "?"
            else:
                key = (p.cfg.method, p.cfg.dataset, p.cfg.preset, p.cfg.seed)
                if cost.shared_training and key in trained:
                    start = p.steps  # a model another run of the sweep trains and caches
                trained.add(key)
                core_seconds += cost.core_seconds(p.steps, start)
                estimate = _minutes(cost.seconds(p.steps, start))
        print(f"  {state:<14} {estimate:>8}  {run.id}  ({p.steps} steps, threads {p.threads or 'default'})")
    for bench, preset in _datasets(runs):
        location = dataset_location(bench, preset)[0]
        if not Path(location, CARD_FILE).exists():
            print(f"  dataset {bench.name} ({preset}) is made first, into {location}")
    todo = sum(r.state == "queued" for r in runs)
    done = len(runs) - todo
    known = todo - unknown
    estimate = ((f"the {known} with an estimate " if unknown else "")
                + f"about {_minutes(core_seconds / 2)} on a 2-core machine like the one measured "
                "(benchmarks/sweep/costs.py)" if known else "no estimate")
    print(f"{done} done ({sum(r.state == 'published' for r in runs)} of them published records to "
          f"restore), {todo} to run: {estimate}"
          + (f"; {unknown} runs have no estimate" if unknown and known else ""))


def _tables(board: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(board.glob("*.csv"))}


def _print_changed(before: dict[str, bytes], after: dict[str, bytes], board: Path) -> None:
    import csv
    import io

    changed = [name for name, text in after.items() if before.get(name) != text]
    print("tables changed: " + (", ".join(str(board / n) for n in changed) if changed else "none"))
    for name in changed:
        print(f"\n{board / name}")
        for row in csv.DictReader(io.StringIO(after[name].decode())):
            print(f"  {row['row']}  {row['split']} {row['metric']}: {float(row['mean']):.4g} "
                  f"+- {float(row['std'] or 0):.2g} (n={row['n']})")


def _executor(args: argparse.Namespace):
    from benchmarks.sweep.executors import LocalExecutor, RayExecutor

    if args.executor == "ray":
        probe_ray(args.address)
        return RayExecutor(args.address)
    return LocalExecutor()


def sweep(args: argparse.Namespace, report: Callable[[Path], None]) -> int:
    """The command; ``report(board)`` rebuilds the tables of a leaderboard folder (`mvbench report`)."""
    check_executor(args.executor, None, args.address)
    for flag in ("jobs", "threads"):
        if getattr(args, flag) is not None and getattr(args, flag) < 1:
            raise UsageError(f"--{flag} must be at least 1, got {getattr(args, flag)}")
    spec = load_spec(args.spec)
    runs = plan(spec, args.threads, args.only)
    if args.dry_run:
        dry_run(spec, runs)
        return 0
    executor = _executor(args)  # a Ray address with no cluster is a usage error before anything is made
    try:
        for run in runs:
            if run.state == "published":
                published.restore(spec.publish, run.prepared)
        for bench, preset in _datasets(runs):
            ensure_dataset(bench, preset, log=lambda m: print(m, file=sys.stderr, flush=True))
        queued = [r for r in runs if r.state == "queued"]
        capacity = args.jobs or spec.jobs
        if args.executor == "ray" and queued and not args.jobs:  # as many as the cluster has CPUs for
            capacity = executor.cpus() // max(r.cpus for r in queued)
        print(f"{spec.path}: {len(queued)} to run, {len(runs) - len(queued)} done before", file=sys.stderr,
              flush=True)
        with LiveTable(runs) as view:
            run_all(runs, executor, max(1, capacity), view)
    except Interrupted as exc:
        print(f"mvbench: {exc}", file=sys.stderr)
        return 130
    finally:
        executor.close()
    failed = [r for r in runs if r.state == "failed"]
    for run in failed:
        print(f"failed twice: {run.id}: {run.error} (log: {run.task.log})", file=sys.stderr)
    print(f"{sum(r.state == 'done' for r in runs)} runs done, {len(failed)} failed, "
          f"{sum(r.state in ('skipped', 'published') for r in runs)} done before")
    if spec.publish:
        board = Path(spec.publish)
        before = _tables(board)
        published.publish(board, [r.prepared for r in runs])
        try:
            report(board)
        except UsageError as exc:
            print(f"mvbench: report: {exc}", file=sys.stderr)
            return 1
        _print_changed(before, _tables(board), board)
    return 1 if failed else 0
