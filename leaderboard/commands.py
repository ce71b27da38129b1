"""The command that reproduces a table row, from its records and their file names.

A run's hyperparameter overrides and study flags are in its folder name (`benchmarks.runner.RunConfig.
run_dir`: ``<method>[,key=value...][+flag...][@precision]``), which a published record keeps in its
own name (``<variant>--<dataset>-<preset>--seed-<n>.json``, ``leaderboard/results/README.md``); a
record under any other name gives the command without them, and says so. A submission's row gives
its `mvbench submit` command.
"""

from __future__ import annotations

import re
import shlex
from collections.abc import Sequence
from pathlib import PurePosixPath

from leaderboard.records import ResultRecord

_PUBLISHED = re.compile(r"(?P<variant>[^/]+)--[^/]+--seed-\d+\.json")
_RUN = re.compile(r"(?P<variant>[^/]+)/[^/]+/seed-\d+\.json")


def variant_of(link: str | None) -> str | None:
    """The run folder's variant a record file's name or path holds, or None."""
    if not link:
        return None
    path = PurePosixPath(link)
    for pattern, text in ((_PUBLISHED, path.name), (_RUN, "/".join(path.parts[-3:]))):
        match = pattern.fullmatch(text)
        if match:
            return match["variant"]
    return None


def command(records: Sequence[ResultRecord], links: Sequence[str | None]) -> str:
    """The command line that makes every record of a row (one seed list), shell-quoted."""
    first = records[0]
    seeds = ",".join(str(r.seed) for r in records)
    if first.submission is not None:
        args = ["mvbench", "submit", first.submission["file"], "--dataset", first.dataset, "--preset",
                first.preset, "--method", first.method, "--label", first.label or first.method,
                "--seed", seeds]
        return shlex.join(args)
    args = ["mvbench", "run", "--method", first.method, "--dataset", first.dataset, "--preset", first.preset,
            "--seeds", seeds]
    if first.eval_dataset:
        args += ["--eval-dataset", first.eval_dataset["dataset"]]
    variants = {variant_of(link) for link in links}
    variant = variants.pop() if len(variants) == 1 else None
    if variant is None or not variant.startswith(first.method):
        return shlex.join(args) + "  # and the record's config (its file name holds no variant)"
    variant, _, precision = variant.partition("@")
    base, *flags = variant.split("+")
    for pair in base.split(",")[1:]:
        args += ["--hparam", pair]
    args += [f"--{flag}" for flag in flags]
    if precision:
        args += ["--precision", precision]
    return shlex.join(args)
