"""``mvbench``: run baselines on fixed splits, report leaderboard tables, measure performance.

``mvbench list`` imports no torch: the registries hold lazy references.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys

from benchmarks.environment import machine
from generators.cli_support import UsageParser, importable_working_dir
from generators.errors import UsageError


def cmd_perf(args: argparse.Namespace) -> int:
    from benchmarks.perf import CASES

    names = args.case or CASES.names()
    cases = [(name, CASES.get(name)) for name in names]
    flags = (" --quick" if args.quick else "") + "".join(f" --case {n}" for n in args.case or [])
    command = f"mvbench perf{flags}"
    header = [
        f"`{command}` — {datetime.date.today().isoformat()} — {machine()}",
        "",
        "| case | measure | value | target |",
        "| --- | --- | --- | --- |",
    ]
    print("\n".join(header), flush=True)
    rows = []
    for _name, run in cases:
        for figure in run(quick=args.quick):
            rows.append(figure.row())
            print(rows[-1], flush=True)
    if args.record:
        with open(args.record, "a") as f:
            f.write("\n" + "\n".join(header + rows) + "\n")
    return 0


def cmd_list(args: argparse.Namespace) -> int:
    from benchmarks.registry import DATASETS, METHODS, methods_for

    datasets = DATASETS.names()
    if not datasets:
        print("no benchmark datasets registered yet (they arrive with their recipes)")
    width = max([len(m) for m in METHODS.names()] + [6])
    print(f"{'method':<{width}}  " + "  ".join(datasets))
    for method in METHODS.names():
        marks = ["x".center(len(d)) if method in methods_for(d) else "-".center(len(d)) for d in datasets]
        print(f"{method:<{width}}  " + "  ".join(marks))
    for name in datasets:
        d = DATASETS.get(name)
        pinned = ", ".join(f"{p} {f[:12]}" for p, f in d.fingerprints.items()) or "none pinned"
        print(f"  {name}: recipe {d.recipe}, headline {d.headline}, metrics {', '.join(d.metrics)}; {pinned}")
    _print_variants(METHODS)
    return 0


def _print_variants(methods) -> None:
    """The methods' variants (e.g. the slot inits), as a method x value matrix per hyperparameter."""
    for key in sorted({k for m in methods.names() for k in methods.get(m).variants}):
        names = [m for m in methods.names() if key in methods.get(m).variants]
        widest = sorted(names, key=lambda m: -len(methods.get(m).variants[key]))  # its order first
        values = list(dict.fromkeys(v for m in widest for v in methods.get(m).variants[key]))
        width = max(len(m) for m in names)
        print(f"\n--hparam {key}=")
        print(f"{'method':<{width}}  " + "  ".join(values))
        for m in names:
            marks = [("x" if v in methods.get(m).variants[key] else "-").center(len(v)) for v in values]
            print(f"{m:<{width}}  " + "  ".join(marks))


def _seeds(text: str) -> list[int]:
    try:
        seeds = [int(s) for s in text.split(",") if s.strip()]
    except ValueError as exc:
        raise UsageError(f"--seeds must be comma-separated integers, got {text!r}") from exc
    if not seeds or len(set(seeds)) != len(seeds) or min(seeds) < 0:
        raise UsageError(f"--seeds needs distinct integers >= 0, got {text!r}")
    return seeds


def _hparams(pairs: list[str] | None) -> dict:
    """``--hparam KEY=VALUE`` (repeatable): VALUE is read as JSON (numbers, true, lists) or else
    kept as a string, e.g. ``--hparam aggregator=ca --hparam fcl_weight=0.5``."""
    import json

    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise UsageError(f"--hparam needs KEY=VALUE, got {pair!r}")
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def cmd_run(args: argparse.Namespace) -> int:
    from benchmarks.progress import TrainProgress
    from benchmarks.registry import DATASETS, METHODS, methods_for
    from benchmarks.runner import Interrupted, RunConfig, prepare, run
    from benchmarks.task import STUDY_FLAGS

    entry = METHODS.get(args.method)
    datasets = (
        [args.dataset] if args.dataset else list(entry.default_datasets)
        or [d for d in DATASETS.names() if args.method in methods_for(d)]
    )
    if not datasets:
        raise UsageError(f"no benchmark dataset is registered for {args.method!r}")
    flags = {f: getattr(args, f) for f in STUDY_FLAGS}
    hparams, seeds = _hparams(args.hparam), _seeds(args.seeds)
    configs = [
        RunConfig(args.method, dataset, args.preset, seed, args.steps, args.eval_every, args.device,
                  args.workers, args.out, hparams, **flags, eval_dataset=args.eval_dataset,
                  threads=args.threads, precision=args.precision, save_predictions=args.save_predictions)
        for dataset in datasets
        for seed in seeds
    ]
    for cfg in configs:  # every usage error before the first run starts or any data is made
        prepare(cfg, args.resume)
    for cfg in configs:
        progress = TrainProgress(f"{args.method} {cfg.dataset} seed {cfg.seed}", quiet=args.quiet)
        try:
            path = run(cfg, resume=args.resume, log=lambda m: print(m, file=sys.stderr), progress=progress)
        except Interrupted as exc:
            print(f"mvbench: {exc}", file=sys.stderr)
            return 130
        print(f"wrote {path}")
    return 0


def _record_files(paths: list[str]) -> list[str]:
    from pathlib import Path

    files = []
    for given in paths:
        path = Path(given)
        if path.is_dir():
            files += sorted(str(p) for p in path.rglob("*.json") if ".ckpt" not in p.parent.name)
        elif path.exists():
            files.append(str(path))
        else:
            raise UsageError(f"no such record file or folder: {given}")
    if not files:
        raise UsageError("no result records found in " + ", ".join(paths))
    return files


def cmd_report(args: argparse.Namespace) -> int:
    from benchmarks.registry import METHODS, pinned_fingerprints
    from leaderboard.page import write_report
    from leaderboard.records import load_records
    from leaderboard.validate import validate

    pinned = pinned_fingerprints()
    loaded = load_records(_record_files(args.runs))
    accepted, rejected = validate(loaded, set(METHODS.names()), pinned)
    for path, reason in rejected:
        print(f"rejected {path}: {reason}", file=sys.stderr)
    if not accepted:
        raise UsageError(f"all {len(rejected)} records were rejected; no tables written")
    # the pages link each record's file, relative to where they are written
    paths = {id(record): path for path, record in loaded}
    links = [os.path.relpath(paths[id(r)], args.out).replace(os.sep, "/") for r in accepted]
    try:
        written = write_report(accepted, args.out, links)
    except (OSError, ValueError) as exc:
        raise UsageError(f"cannot write the report to {args.out}: {exc}") from exc
    print(f"{len(accepted)} records accepted, {len(rejected)} rejected; wrote {', '.join(written)}")
    return 1 if rejected and args.strict else 0


def cmd_submit(args: argparse.Namespace) -> int:
    from benchmarks.submission.record import submit

    out = args.out or f"submissions/{args.method}--{args.dataset}-{args.preset}--seed-{args.seed}.json"
    path = submit(args.predictions, args.dataset, args.preset, out, args.method, args.label, args.seed,
                  args.fingerprint, log=lambda m: print(m, file=sys.stderr))
    print(f"wrote {path}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from pathlib import Path

    from benchmarks.sweep.command import sweep

    def report(board: Path) -> None:
        cmd_report(argparse.Namespace(runs=[str(board / "results")], out=str(board), strict=False))

    return sweep(args, report)


def build_parser() -> argparse.ArgumentParser:
    parser = UsageParser(prog="mvbench", description="Run baselines, report leaderboards, measure speed.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=UsageParser)
    p = sub.add_parser("list", help="the method x dataset matrix")
    p.set_defaults(func=cmd_list)

    p = sub.add_parser("run", help="train, select on val_ic, evaluate test_ic/test_cc, write records")
    p.add_argument("--method", required=True)
    p.add_argument("--dataset", help="a benchmark dataset (default: the method's default ones, else "
                   "every one it is registered for)")
    p.add_argument("--threads", type=int, help="torch CPU threads (default: the task kind's: 1 for 6D pose, "
                   "whose many small operations run faster on one; else torch's default)")
    p.add_argument("--eval-dataset", help="evaluate the test splits of this benchmark dataset of the same "
                   "kind instead (e.g. --dataset mcms-pbr --eval-dataset mcms-occlusion)")
    p.add_argument("--precision", default="fp32", choices=("fp32", "bf16", "auto"),
                   help="what training and evaluation compute in: float32, bfloat16 autocast, or auto "
                   "(bf16 where the CPU or GPU has it natively, else fp32; default: fp32)")
    p.add_argument("--preset", default="tiny", choices=("tiny", "small", "paper"))
    p.add_argument("--seeds", default="0", help="comma-separated seeds (default: 0)")
    p.add_argument("--steps", type=int, help="training steps (default: the method's)")
    p.add_argument("--eval-every", type=int, help="validate every N steps (default: steps/10)")
    p.add_argument("--device", default="auto", help="auto, cpu or cuda[:N] (default: auto)")
    p.add_argument("--workers", type=int, default=0, help="DataLoader workers (default: 0)")
    p.add_argument("--out", default="runs", help="folder for records and checkpoints (default: runs)")
    p.add_argument("--hparam", action="append", metavar="KEY=VALUE",
                   help="override a method hyperparameter (repeatable), e.g. aggregator=ca")
    p.add_argument("--da", action="store_true",
                   help="data augmentation of training images (Affine, Dropout; CropAndPad on the pose sets; "
                        "contrast, brightness, blur on shapenet2d)")
    p.add_argument("--ta", action="store_true",
                   help="task augmentation: one label offset per training task, from the thesis' set")
    p.add_argument("--mr", action="store_true",
                   help="meta-regularisation with the thesis' beta (pascal1d 1e-4, shapenet1d/2d 1e-7)")
    p.add_argument("--dr", action="store_true",
                   help="domain randomisation (shapenet2d): new backgrounds for the training images every "
                        "steps/250 steps")
    p.add_argument("--resume", action="store_true",
                   help="continue from the last checkpoint (a finished run is left as it is)")
    p.add_argument("--save-predictions", action="store_true",
                   help="also write the test splits' predictions beside the record, in the submission "
                        "format of the kind (seed-N.predictions.jsonl, .csv or .parquet: docs/submit.md)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("report", help="validate result records and write the leaderboard tables")
    p.add_argument("runs", nargs="+", help="record files or folders (searched recursively)")
    p.add_argument("--out", default="leaderboard", help="folder for README.md, CSVs, SVG plots, index.html")
    p.add_argument("--strict", action="store_true", help="exit 1 if any record was rejected")
    p.set_defaults(func=cmd_report)
    p = sub.add_parser("submit", help="score a predictions file on the pinned test splits, write a record")
    p.add_argument("predictions", help="a BOP results CSV (pose), a Parquet file of PNG masks (discovery) "
                                       "or a JSON Lines file (regression, grasp: docs/submit.md)")
    p.add_argument("--dataset", required=True, help="the benchmark dataset the predictions are for")
    p.add_argument("--preset", default="tiny", choices=("tiny", "small", "paper"))
    p.add_argument("--method", default="submission", help="the record's method name (default: submission)")
    p.add_argument("--label", help="the table row's name (default: the method)")
    p.add_argument("--seed", type=int, default=0, help="the training seed behind them (default: 0)")
    p.add_argument("--fingerprint", help="the fingerprint of the data the predictions were made on (at "
                   "least 12 characters; required for a BOP CSV, which names no data)")
    p.add_argument("--out", help="the record file to write (default: submissions/<method>--<dataset>-"
                   "<preset>--seed-<n>.json)")
    p.set_defaults(func=cmd_submit)

    p = sub.add_parser("sweep", help="a grid of runs from a spec file (benchmarks/sweeps/*.toml), resumable")
    p.add_argument("spec", help="the sweep spec, e.g. benchmarks/sweeps/chapter3.toml")
    p.add_argument("--executor", default="local", choices=("local", "ray"),
                   help="local worker processes, or one Ray task per run (default: local)")
    p.add_argument("--address", help="the Ray cluster (HOST:PORT, ray://HOST:PORT or auto; default: a "
                   "local one)")
    p.add_argument("--jobs", type=int, help="runs at once (default: the spec's jobs; ray: as its CPUs allow)")
    p.add_argument("--threads", type=int, help="torch CPU threads of every run (default: the spec's)")
    p.add_argument("--only", action="append", metavar="PATTERN",
                   help="only the runs matching this glob (repeatable), e.g. '*/shapenet1d-small/*'")
    p.add_argument("--dry-run", action="store_true",
                   help="print the runs, what is done and the estimated cost; run nothing")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("perf", help="run the performance suite and print a PERF.md table")
    p.add_argument("--case", action="append", help="only this case (repeatable)")
    p.add_argument("--quick", action="store_true", help="smaller sizes, for a smoke run")
    p.add_argument("--record", metavar="PERF_MD", help="append the table to this file")
    p.set_defaults(func=cmd_perf)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    importable_working_dir()
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except UsageError as exc:
        print(f"mvbench: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
