"""Train a method on a benchmark dataset, select on ``val_ic``, evaluate the test splits, record.

One run is (method, dataset, preset, seed). The checkpoint folder holds ``last.pt`` (written on
Ctrl-C / SIGTERM and at the end) and ``best.pt`` (the best validation score so far); ``--resume``
continues from ``last.pt`` and, because every training batch is a function of (seed, step) and the
torch RNG state is saved, ends with the same result as an uninterrupted run on the CPU. Test
splits are never used for selection.
"""

from __future__ import annotations

import datetime
import os
import signal
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from baselines.api import Method, TaskSpec
from benchmarks import environment
from benchmarks.episodes import TaskIndex, TrainEpisodes, eval_batches, train_loader
from benchmarks.metrics import HIGHER_IS_BETTER, METRICS
from benchmarks.registry import DATASETS, METHODS, BenchmarkDataset, methods_for
from generators.dataset import Dataset, open_dataset
from generators.errors import UsageError
from generators.registry import resolve
from leaderboard.records import SCHEMA_VERSION, ResultRecord, write_record

EVAL_SPLITS = ("val_ic", "test_ic", "test_cc")


class Interrupted(Exception):
    """Training stopped by a signal after writing a checkpoint."""


@dataclass(frozen=True)
class RunConfig:
    method: str
    dataset: str
    preset: str = "tiny"
    seed: int = 0
    steps: int | None = None  # default: the method's
    eval_every: int | None = None  # default: steps // 10
    device: str = "auto"
    workers: int = 0
    out: str = "runs"
    hparams: dict[str, Any] = field(default_factory=dict)

    def run_dir(self) -> Path:
        """``out/<method>[,key=value...]/<dataset>-<preset>``: variants never share files."""
        variant = "".join(f",{k}={v}" for k, v in sorted(self.hparams.items()))
        return Path(self.out) / f"{self.method}{variant}" / f"{self.dataset}-{self.preset}"

    def record_path(self) -> Path:
        return self.run_dir() / f"seed-{self.seed}.json"

    def checkpoint_dir(self) -> Path:
        return self.run_dir() / f"seed-{self.seed}.ckpt"


def dataset_location(bench: BenchmarkDataset, preset: str) -> tuple[str, Any, Any]:
    """(folder, recipe, config) of a benchmark dataset at a preset, under $MVSUITE_HOME."""
    from generators.cli_support import default_dataset_dir, recipe_class

    recipe = recipe_class(bench.recipe)()
    config = recipe.Config.preset(preset, **bench.config)
    return default_dataset_dir(recipe.dirname(config, preset)), recipe, config


def ensure_dataset(bench: BenchmarkDataset, preset: str, log=print) -> Dataset:
    """Open the dataset, generating it first (with a message) if it is not there."""
    from generators.card import CARD_FILE
    from generators.framework import make_dataset

    location, recipe, config = dataset_location(bench, preset)
    if not Path(location, CARD_FILE).exists():
        log(f"dataset {bench.name} ({preset}) not found; generating it into {location}")
        make_dataset(recipe, config, location, seed=bench.seed, preset=preset)
    dataset = open_dataset(location)
    pinned = bench.fingerprints.get(preset)
    if pinned and dataset.card.fingerprint != pinned:
        log(f"warning: {location} has fingerprint {dataset.card.fingerprint[:12]}, the registry pins "
            f"{pinned[:12]}; mvbench report will reject records made from it")
    return dataset


def score(bench: BenchmarkDataset, pred: np.ndarray, target: np.ndarray) -> dict[str, float]:
    """Every metric of the dataset over all target samples (arrays of shape (N, D))."""
    out = {}
    for name in bench.metrics:
        value = np.asarray(METRICS.get(name)(pred, target), dtype=np.float64)
        out[name] = float(value.mean())
    return out


def evaluate(method: Method, bench: BenchmarkDataset, index: TaskIndex, device: str) -> dict[str, float]:
    preds, targets = [], []
    with torch.no_grad():
        for batch in eval_batches(index, bench.eval_context, bench.targets, bench.tasks_per_batch):
            batch = batch.to(device)
            preds.append(method.predict(batch).reshape(-1, batch.target_y.shape[-1]).cpu().numpy())
            targets.append(batch.target_y.reshape(-1, batch.target_y.shape[-1]).cpu().numpy())
    return score(bench, np.concatenate(preds), np.concatenate(targets))


def _better(new: float, old: float | None, higher: bool) -> bool:
    return old is None or (new > old if higher else new < old)


@contextmanager
def _stop_on_signals() -> Iterator[dict[str, bool]]:
    flag = {"stop": False}

    def handler(signum, frame):  # noqa: ARG001
        flag["stop"] = True

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield flag
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def _save(path: Path, obj: dict[str, Any]) -> None:
    tmp = path.with_name(f".tmp-{path.name}")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def run(cfg: RunConfig, resume: bool = False, log=print, progress=None) -> Path:
    """Train, select, evaluate and write the result record; returns the record's path."""
    bench = DATASETS.get(cfg.dataset)
    entry = METHODS.get(cfg.method)
    if cfg.method not in methods_for(cfg.dataset):
        raise UsageError(f"method {cfg.method!r} is not registered for dataset {cfg.dataset!r}")
    steps = entry.steps if cfg.steps is None else cfg.steps
    if steps < 1:
        raise UsageError(f"--steps must be at least 1, got {steps}")
    eval_every = cfg.eval_every or max(1, steps // 10)
    device = environment.resolve_device(cfg.device)
    ckpt_dir = cfg.checkpoint_dir()
    if cfg.record_path().exists() and not resume:
        raise UsageError(f"{cfg.record_path()} exists; delete it or pass --resume")
    hparams = {**entry.defaults.get(cfg.dataset, {}), **cfg.hparams}

    dataset = ensure_dataset(bench, cfg.preset, log)
    indexes = {s: TaskIndex(dataset, s, bench.inputs, bench.label, bench.task_key)
               for s in ("train", *EVAL_SPLITS) if s in dataset.splits}
    if "train" not in indexes or "val_ic" not in indexes:
        raise UsageError(f"{dataset.card.name} needs train and val_ic splits")
    sample = indexes["train"].images(indexes["train"].tasks[0][:1])[0]
    spec = TaskSpec(tuple(sample.shape), indexes["train"].labels.shape[1], bench.label_kind,
                    bench.label_period)
    torch.manual_seed(cfg.seed)
    try:
        method: Method = resolve(entry.ref)(spec, hparams, cfg.seed, device)
    except ValueError as exc:  # an unknown or invalid hyperparameter
        raise UsageError(f"{cfg.method}: {exc}") from exc
    higher = HIGHER_IS_BETTER[bench.headline]

    state: dict[str, Any] = {"step": 0, "best_score": None, "best_step": None, "train_seconds": 0.0}
    last, best = ckpt_dir / "last.pt", ckpt_dir / "best.pt"
    if resume and last.exists():
        saved = torch.load(last, weights_only=True)
        method.load_state_dict(saved["method"])
        torch.set_rng_state(saved["torch_rng"])
        state = saved["state"]
        log(f"resuming {cfg.method} on {cfg.dataset} seed {cfg.seed} at step {state['step']}")
    ckpt_dir.mkdir(parents=True, exist_ok=True)

    def checkpoint() -> None:
        _save(last, {"method": method.state_dict(), "torch_rng": torch.get_rng_state(), "state": state})

    episodes = TrainEpisodes(indexes["train"], cfg.seed, steps, bench.tasks_per_batch, bench.context_range,
                             bench.targets, start=state["step"])
    started = time.perf_counter() - state["train_seconds"]
    if progress is not None:
        progress.start(steps, state["step"])
    try:
        with _stop_on_signals() as flag:
            for batch in train_loader(episodes, cfg.workers):
                losses = method.train_step(batch.to(device))
                state["step"] += 1
                if progress is not None:
                    progress.advance(losses)
                if state["step"] % eval_every == 0 or state["step"] == steps:
                    value = evaluate(method, bench, indexes["val_ic"], device)[bench.headline]
                    if _better(value, state["best_score"], higher):
                        state["best_score"], state["best_step"] = value, state["step"]
                        _save(best, {"method": method.state_dict()})
                if flag["stop"]:
                    state["train_seconds"] = time.perf_counter() - started
                    checkpoint()
                    raise Interrupted(f"stopped at step {state['step']}; checkpoint {last} "
                                      "(rerun with --resume)")
    finally:
        if progress is not None:
            progress.stop()
    state["train_seconds"] = time.perf_counter() - started
    checkpoint()

    method.load_state_dict(torch.load(best, weights_only=True)["method"])
    eval_start = time.perf_counter()
    metrics = {s: evaluate(method, bench, indexes[s], device) for s in EVAL_SPLITS if s in indexes}
    record = {
        "schema_version": SCHEMA_VERSION,
        "method": cfg.method, "method_version": type(method).version,
        "dataset": cfg.dataset, "recipe": dataset.card.recipe,
        "recipe_version": dataset.card.recipe_version, "variant": dataset.card.config.get("variant"),
        "preset": cfg.preset, "fingerprint": dataset.card.fingerprint,
        "seed": cfg.seed, "config": {**method.hparams, "steps": steps, "eval_every": eval_every,
                                     "best_step": state["best_step"]},
        "steps": steps, "metrics": metrics, "headline": bench.headline,
        "metric_info": {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": m} for m in bench.metrics},
        "train_seconds": round(state["train_seconds"], 3),
        "eval_seconds": round(time.perf_counter() - eval_start, 3),
        "device": environment.device_name(device), "hardware": environment.machine(),
        "software": environment.versions(), "git_commit": environment.git_commit(),
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "created_by": f"mvsuite {environment.versions().get('mvsuite', '?')}",
    }
    cfg.record_path().parent.mkdir(parents=True, exist_ok=True)
    write_record(ResultRecord(**record), cfg.record_path())
    return cfg.record_path()
