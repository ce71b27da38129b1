"""``mvbench``: benchmarks of mvsuite. For now the performance suite (``mvbench perf``);
the method runner and leaderboard commands arrive with the benchmark harness."""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys

from generators.errors import UsageError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{message} (see: {self.prog} --help)")


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return f"{cores} cores, {cpu}, Python {platform.python_version()}"


def cmd_perf(args: argparse.Namespace) -> int:
    from benchmarks.perf import CASES

    names = args.case or CASES.names()
    cases = [(name, CASES.get(name)) for name in names]
    flags = (" --quick" if args.quick else "") + "".join(f" --case {n}" for n in args.case or [])
    command = f"mvbench perf{flags}"
    header = [f"`{command}` — {datetime.date.today().isoformat()} — {machine()}", "",
              "| case | measure | value | target |", "| --- | --- | --- | --- |"]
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


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mvbench", description="Benchmarks of mvsuite.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("perf", help="run the performance suite and print a PERF.md table")
    p.add_argument("--case", action="append", help="only this case (repeatable)")
    p.add_argument("--quick", action="store_true", help="smaller sizes, for a smoke run")
    p.add_argument("--record", metavar="PERF_MD", help="append the table to this file")
    p.set_defaults(func=cmd_perf)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except UsageError as exc:
        print(f"mvbench: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
