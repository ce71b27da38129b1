"""Published result records and a run folder's are one file under two names:
``BOARD/results/<variant>--<dataset>-<preset>--seed-<n>.json`` and
``RUNS/<variant>/<dataset>-<preset>/seed-<n>.json``.

    .venv/bin/python scripts/published_records.py publish RUNS [--board leaderboard]
    .venv/bin/python scripts/published_records.py restore RUNS [--board leaderboard] [--datasets GLOB]

``publish`` copies every finished record of RUNS into BOARD/results (then rebuild the tables with
``mvbench report leaderboard/results/*.json --out leaderboard``). ``restore`` copies the published
records whose ``<dataset>-<preset>`` matches GLOB into RUNS where missing, so that ``mvbench run
--resume`` skips them: on a fresh clone, a reproduction grid longer than one sitting goes on from
what was committed. Only records made on the data the registry pins now are restored (a record on
data pinned before is to be run again).
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import shutil
import sys
from pathlib import Path


def publish(runs: Path, board: Path) -> list[Path]:
    out = []
    for record in sorted(runs.glob("*/*/seed-*.json")):
        target = board / "results" / f"{record.parent.parent.name}--{record.parent.name}--{record.name}"
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(record, target)
        out.append(target)
    return out


def _on_pinned_data(record: dict, pins: dict[tuple[str, str], str]) -> bool:
    preset = record.get("preset")
    if pins.get((record.get("dataset"), preset)) != record.get("fingerprint"):
        return False
    test = record.get("eval_dataset")
    return not test or pins.get((test.get("dataset"), preset)) == test.get("fingerprint")


def restore(runs: Path, board: Path, datasets: str, pins: dict[tuple[str, str], str]) -> list[Path]:
    out = []
    for record in sorted((board / "results").glob("*--*--seed-*.json")):
        variant, run_name, seed = record.stem.split("--")
        if not fnmatch.fnmatch(run_name, datasets):
            continue
        target = runs / variant / run_name / f"{seed}.json"
        if target.exists() or not _on_pinned_data(json.loads(record.read_text()), pins):
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(record, target)
        out.append(target)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=("publish", "restore"))
    parser.add_argument("runs", type=Path)
    parser.add_argument("--board", type=Path, default=Path("leaderboard"))
    parser.add_argument("--datasets", default="*", help="restore: a glob on <dataset>-<preset>")
    args = parser.parse_args(argv)
    if args.action == "publish":
        if not args.runs.is_dir():
            print(f"published_records: error: {args.runs} is not a run folder", file=sys.stderr)
            return 2
        copied = publish(args.runs, args.board)
    else:
        from benchmarks.registry import pinned_fingerprints

        copied = restore(args.runs, args.board, args.datasets, pinned_fingerprints())
    print(f"{args.action}: {len(copied)} records")
    return 0


if __name__ == "__main__":
    sys.exit(main())
