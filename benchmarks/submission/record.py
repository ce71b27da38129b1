"""`mvbench submit`: score a predictions file against the pinned test splits and write its record."""

from __future__ import annotations

import datetime
import hashlib
import time
from pathlib import Path

from benchmarks import environment
from benchmarks.registry import DATASETS
from benchmarks.submission import FORMATS
from generators.errors import UsageError
from leaderboard.records import SCHEMA_VERSION, ResultRecord, write_record


def submit(predictions: str | Path, dataset: str, preset: str, out: str | Path, method: str = "submission",
           label: str | None = None, seed: int = 0, fingerprint: str | None = None, log=print) -> Path:
    """Score ``predictions`` and write the record to ``out``; nothing is written on a usage error."""
    from benchmarks.runner import ensure_dataset

    path, out = Path(predictions), Path(out)
    bench = DATASETS.get(dataset)
    fmt = FORMATS.get(bench.kind)
    if not path.is_file():
        raise UsageError(f"no such predictions file: {path}")
    if path.suffix != fmt.suffix:
        raise UsageError(f"{path}: {bench.kind} predictions are a {fmt.suffix} file "
                         f"({fmt.name}: docs/submit.md)")
    if out.exists():
        raise UsageError(f"{out} exists; delete it or pass another --out")
    if seed < 0:
        raise UsageError(f"--seed must be an integer >= 0, got {seed}")
    pinned = bench.fingerprints.get(preset)
    if pinned is None:
        raise UsageError(f"{dataset} has no pinned fingerprint at preset {preset!r}; submissions are scored "
                         "on pinned data only")
    if fingerprint is not None and (len(fingerprint) < 12 or not pinned.startswith(fingerprint)):
        raise UsageError(f"--fingerprint {fingerprint[:12]} is not the pinned {pinned[:12]} of "
                         f"{dataset}/{preset}")
    data = ensure_dataset(bench, preset, log)
    if data.card.fingerprint != pinned:
        raise UsageError(f"the local {dataset}/{preset} has fingerprint {data.card.fingerprint[:12]}, "
                         f"not the pinned {pinned[:12]}; cannot score against it")
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    start = time.perf_counter()
    scored = fmt.score(path, bench, data, fingerprint)
    software = environment.versions()
    config = {**scored.config, **({"not_rescored": scored.not_rescored} if scored.not_rescored else {})}
    record = ResultRecord(
        schema_version=SCHEMA_VERSION, method=method, method_version="submission", dataset=dataset,
        recipe=data.card.recipe, recipe_version=data.card.recipe_version,
        variant=data.card.config.get("variant"), preset=preset, fingerprint=data.card.fingerprint,
        seed=seed, config=config, steps=0, metrics=scored.metrics, headline=bench.headline,
        metric_info=scored.metric_info, train_seconds=0.0,
        eval_seconds=round(time.perf_counter() - start, 3), device="cpu", hardware=environment.machine(),
        software=software, git_commit=environment.git_commit(),
        date=datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        created_by=f"mvsuite {software.get('mvsuite', '?')} (mvbench submit)", label=label or method,
        per_category=scored.per_category,
        submission={"file": path.name, "format": fmt.name, "sha256": digest})
    out.parent.mkdir(parents=True, exist_ok=True)
    write_record(record, out)
    return out
