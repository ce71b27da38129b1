"""Published result records and a run folder's are one file under two names:
``BOARD/results/<variant>--<dataset>-<preset>--seed-<n>.json`` and
``RUNS/<variant>/<dataset>-<preset>/seed-<n>.json``.

    .venv/bin/python scripts/published_records.py publish RUNS [--board leaderboard]
    .venv/bin/python scripts/published_records.py restore RUNS [--board leaderboard] [--datasets GLOB]

``publish`` copies every finished record of RUNS into BOARD/results (then rebuild the tables with
``mvbench report leaderboard/results/*.json --out leaderboard``). ``restore`` copies the published
records whose ``<dataset>-<preset>`` matches GLOB into RUNS where missing, so that ``mvbench run
--resume`` skips them: on a fresh clone, a reproduction grid longer than one sitting goes on from
what was committed. Only records made on the data the registry pins now, and scored on as many
evaluation draws as it asks now, are restored (another record is to be run, or scored, again).
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import re
import shutil
import sys
from pathlib import Path

RECORD_NAME = re.compile(r"seed-[0-9]+\.json")


def publish(runs: Path, board: Path) -> list[Path]:
    out = []
    for record in sorted(runs.glob("*/*/seed-*.json")):
        if not RECORD_NAME.fullmatch(record.name):  # e.g. a record set aside as seed-0.old.json
            continue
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


def _on_current_protocol(record: dict, draws: dict[str, int]) -> bool:
    return (record.get("config") or {}).get("eval_draws", 1) == draws.get(record.get("dataset"), 1)


def restore(runs: Path, board: Path, datasets: str, pins: dict[tuple[str, str], str],
            draws: dict[str, int] | None = None) -> list[Path]:
    """``draws``: dataset -> the evaluation draws the registry asks for (absent: one)."""
    out = []
    for record in sorted((board / "results").glob("*--*--seed-*.json")):
        variant, run_name, seed = record.stem.split("--")
        if not fnmatch.fnmatch(run_name, datasets):
            continue
        target = runs / variant / run_name / f"{seed}.json"
        data = json.loads(record.read_text())
        if target.exists() or not _on_pinned_data(data, pins) or not _on_current_protocol(data, draws or {}):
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
        from benchmarks.registry import DATASETS, pinned_fingerprints

        draws = {name: DATASETS.get(name).eval_draws for name in DATASETS.names()}
        copied = restore(args.runs, args.board, args.datasets, pinned_fingerprints(), draws)
    print(f"{args.action}: {len(copied)} records")
    return 0


if __name__ == "__main__":
    sys.exit(main())
