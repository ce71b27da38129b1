"""Train a method on a benchmark dataset, select on ``val_ic``, evaluate the test splits, record.

One run is (method, dataset, preset, seed). The checkpoint folder holds ``last.pt`` (written on
Ctrl-C / SIGTERM and at the end) and ``best.pt`` (the best validation score so far); ``--resume``
continues from ``last.pt`` and, because every training batch is a function of (seed, step) and the
torch RNG state is saved, ends with the same result as an uninterrupted run on the CPU; resuming a
run whose record exists returns at once. Test splits are never used for selection.

The runner knows the `benchmarks.task.Task` protocol and never a task kind: the dataset's kind
names its `Task` class in `benchmarks.task.TASKS`, which checks the study flags (``--da``, ``--ta``,
``--mr``, ``--dr``), builds the training batches, evaluates the splits and adds its analyses to the
record.
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import os
import signal
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch

from baselines import hyperparameters
from baselines.api import Method
from benchmarks import environment
from benchmarks.labels import run_label
from benchmarks.registry import DATASETS, METHODS, BenchmarkDataset, MethodEntry, methods_for
from benchmarks.sampling import train_loader
from benchmarks.task import STUDY_FLAGS, TASKS, Plan, Task, options_of
from generators import portable
from generators.dataset import Dataset, open_dataset
from generators.errors import UsageError
from generators.registry import resolve
from leaderboard.records import SCHEMA_VERSION, RecordError, ResultRecord, load_record, write_record

__all__ = ["Interrupted", "Prepared", "RunConfig", "ensure_dataset", "prepare", "run"]


class Interrupted(Exception):
    """Training stopped by a signal after writing a checkpoint."""


@dataclass(frozen=True)
class RunConfig:
    method: str
    dataset: str
    preset: str = "tiny"
    seed: int = 0
    steps: int | None = None  # default: the method's (for this preset)
    eval_every: int | None = None  # default: steps // 10
    device: str = "auto"
    workers: int = 0
    out: str = "runs"
    hparams: dict[str, Any] = field(default_factory=dict)
    da: bool = False  # data augmentation
    ta: bool = False  # task augmentation
    mr: bool = False  # meta-regularisation (the dataset's beta)
    dr: bool = False  # domain randomisation
    eval_dataset: str | None = None  # test on another benchmark dataset's test splits (same kind)
    threads: int | None = None  # torch CPU threads; default: the task kind's (`Task.default_threads`)
    precision: str = "fp32"  # fp32 | bf16 | auto (bf16 where the device has it natively)
    save_predictions: bool = False  # write the test splits' predictions as a submission (docs/submit.md)

    def flags(self) -> dict[str, bool]:
        return {f: bool(getattr(self, f)) for f in STUDY_FLAGS}

    def run_dir(self) -> Path:
        """``out/<method>[,key=value...][+flag...]/<dataset>-<preset>``: variants never share files."""
        variant = "".join(f",{k}={v}" for k, v in sorted(self.hparams.items()))
        variant += "".join(f"+{f}" for f, on in self.flags().items() if on)
        variant += f"@{self.precision}" if self.precision != "fp32" else ""
        data = self.dataset + (f"-on-{self.eval_dataset}" if self.eval_dataset else "")
        return Path(self.out) / f"{self.method}{variant}" / f"{data}-{self.preset}"

    def record_path(self) -> Path:
        return self.run_dir() / f"seed-{self.seed}.json"

    def predictions_path(self, suffix: str) -> Path:
        return self.run_dir() / f"seed-{self.seed}.predictions{suffix}"

    def checkpoint_dir(self) -> Path:
        return self.run_dir() / f"seed-{self.seed}.ckpt"


def dataset_location(bench: BenchmarkDataset, preset: str) -> tuple[str, Any, Any]:
    """(folder, recipe, config) of a benchmark dataset at a preset, under $MVSUITE_HOME: the recipe's
    own folder name, and ``-seed<N>`` after it for a dataset seed other than 0."""
    from generators.cli_support import default_dataset_dir, recipe_class

    recipe = recipe_class(bench.recipe)()
    config = recipe.Config.preset(preset, **{**bench.config, **bench.preset_config.get(preset, {})})
    name = recipe.dirname(config, preset) + (f"-seed{bench.seed}" if bench.seed else "")
    return default_dataset_dir(name), recipe, config


_VERIFIED: set[tuple[str, str]] = set()  # (folder, fingerprint) checked against the card in this process


def check_checksums(dataset: Dataset, location: str) -> None:
    """Refuse data that does not match its card (`generators.verify.require_intact`): every shard
    and card-listed file is hashed once per dataset and process (about 1 s per GB) before anything
    reads a row of it."""
    from generators.verify import require_intact

    key = (location, dataset.card.fingerprint)
    if key not in _VERIFIED:
        require_intact(dataset)
        _VERIFIED.add(key)


def ensure_dataset(bench: BenchmarkDataset, preset: str, log=print) -> Dataset:
    """Open the dataset, generating it first (with a message) if it is not there, and check its
    files against the card; a folder that holds another config or seed of the recipe is a usage
    error, not the benchmark's data."""
    from generators.card import CARD_FILE
    from generators.framework import make_dataset

    location, recipe, config = dataset_location(bench, preset)
    if not Path(location, CARD_FILE).exists():
        log(f"dataset {bench.name} ({preset}) not found; generating it into {location}")
        if warning := portable.warning():
            log(f"warning: {warning}")
        make_dataset(recipe, config, location, seed=bench.seed, preset=preset)
    dataset = open_dataset(location)
    card = dataset.card
    expected, stored = _plain(config.to_dict()), _plain(card.config)
    # a field the card lacks was added to the recipe after the data was made
    changed = sorted(k for k in expected if k in stored and stored[k] != expected[k])
    if card.recipe != recipe.name or card.seed != bench.seed or changed:
        what = f"config ({', '.join(changed)})" if changed else "recipe or seed"
        raise UsageError(f"{location} holds another {what} than benchmark dataset {bench.name} at {preset}; "
                         "move it away and rerun to make the benchmark's")
    check_checksums(dataset, location)
    pinned = bench.fingerprints.get(preset)
    if pinned and card.fingerprint != pinned:
        log(f"warning: {location} has fingerprint {card.fingerprint[:12]}, the registry pins "
            f"{pinned[:12]}; mvbench report will reject records made from it")
    return dataset


def _better(new: float, old: float | None, higher: bool) -> bool:
    return old is None or (new > old if higher else new < old)


def _better_checkpoint(new: tuple[float, float | None], old: tuple[float | None, float | None],
                       higher: tuple[bool, bool]) -> bool:
    """Model selection on val_ic: a better headline, or the same headline and a better tiebreak."""
    if old[0] is None or new[0] != old[0]:
        return _better(new[0], old[0], higher[0])
    return new[1] is not None and _better(new[1], old[1], higher[1])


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


@dataclass(frozen=True)
class Prepared:
    """A run's configuration resolved and checked, before any data is read."""

    cfg: RunConfig  # with its precision resolved ("auto" -> what runs), so its folder names what ran
    bench: BenchmarkDataset
    entry: MethodEntry
    method_class: type[Method]
    task_class: type[Task]
    plan: Plan
    steps: int
    eval_every: int
    threads: int | None
    eval_bench: BenchmarkDataset | None
    device: str
    precision: str  # fp32 | bf16, "auto" resolved
    hparams: dict[str, Any]  # what the method is built with: the registry's, the command line's, the plan's
    every_hparam: dict[str, Any]  # every hyperparameter, defaults included (the record and checkpoint)
    done: bool = False  # the record exists (with resume: nothing to do)

    def run_config(self) -> dict[str, Any]:
        """What a checkpoint must agree on to be resumed, besides the hyperparameters."""
        return {"steps": self.steps, "eval_every": self.eval_every, "precision": self.precision,
                **self.plan.config}


def prepare(cfg: RunConfig, resume: bool = False) -> Prepared:
    """Every usage error of ``cfg`` that needs no data (`mvbench run` checks all its runs first),
    the existing record and checkpoint included."""
    bench = DATASETS.get(cfg.dataset)
    entry = METHODS.get(cfg.method)
    if cfg.method not in methods_for(cfg.dataset):
        raise UsageError(f"method {cfg.method!r} is not registered for dataset {cfg.dataset!r}")
    steps = entry.preset_steps.get(cfg.preset, entry.steps) if cfg.steps is None else cfg.steps
    if steps < 1:
        raise UsageError(f"--steps must be at least 1, got {steps}")
    if cfg.seed < 0:
        raise UsageError(f"a seed must be an integer >= 0, got {cfg.seed}")
    if cfg.workers < 0:
        raise UsageError(f"--workers must be at least 0 (0: load batches in this process), got {cfg.workers}")
    task_class = TASKS.get(bench.kind)
    options_of(task_class, bench)
    threads = cfg.threads if cfg.threads is not None else task_class.default_threads
    if threads is not None and threads < 1:
        raise UsageError(f"--threads must be at least 1, got {threads}")
    method_class = resolve(entry.ref)
    eval_bench = DATASETS.get(cfg.eval_dataset) if cfg.eval_dataset else None
    if eval_bench is not None and eval_bench.kind != bench.kind:
        raise UsageError(f"--eval-dataset {cfg.eval_dataset} is a {eval_bench.kind} dataset; a run on "
                         f"{cfg.dataset} evaluates on another {bench.kind} dataset")
    plan = task_class.plan(bench, cfg.flags(), steps, method_class.defaults, cfg.hparams, cfg.preset,
                           eval_bench)
    if cfg.save_predictions:
        from benchmarks.submission import FORMATS

        if bench.kind not in FORMATS:
            raise UsageError(f"--save-predictions: the {bench.kind} kind has no submission format yet")
        if cfg.eval_dataset:
            raise UsageError("--save-predictions with --eval-dataset is not supported (a submission is "
                             "scored on its dataset's own test splits)")
    eval_every = cfg.eval_every or max(1, steps // 10)
    if eval_every < 1:
        raise UsageError(f"--eval-every must be at least 1, got {eval_every}")
    device = environment.resolve_device(cfg.device)
    precision = environment.resolve_precision(cfg.precision, device)
    cfg = dataclasses.replace(cfg, precision=precision)
    hparams = {**entry.defaults.get(cfg.dataset, {}), **cfg.hparams, **plan.hparams}
    try:  # every value typed and in range before anything is made (`baselines.hyperparameters`)
        hyperparameters.check(cfg.method, method_class.defaults, method_class.rules, hparams)
    except ValueError as exc:
        raise UsageError(f"{cfg.method}: {exc}") from exc
    every_hparam = _plain({**method_class.defaults, **hparams})
    prepared = Prepared(cfg, bench, entry, method_class, task_class, plan, steps, eval_every, threads,
                        eval_bench, device, precision, hparams, every_hparam)
    record = cfg.record_path()
    if record.exists():
        if not resume:
            raise UsageError(f"{record} exists; delete it or pass --resume")
        try:
            done = load_record(record)
        except RecordError as exc:
            raise UsageError(f"{record}: {exc}; delete it to run again") from exc
        if done.steps != steps:
            raise UsageError(f"{record} is a run of {done.steps} steps, not {steps}; delete it to run again")
        _check_hparams(record, done.config, every_hparam, method_class.defaults)
        return dataclasses.replace(prepared, done=True)
    last = cfg.checkpoint_dir() / "last.pt"
    if resume and last.exists():
        _check_checkpoint(last, prepared)
    return prepared


def _check_checkpoint(last: Path, prepared: Prepared) -> None:
    """Refuse to resume a checkpoint made with another configuration, naming what differs."""
    try:
        state = torch.load(last, weights_only=True)["state"]
    except Exception as exc:  # noqa: BLE001  (a truncated or foreign file)
        raise UsageError(f"{last} cannot be read ({type(exc).__name__}); delete it to start again") from exc
    if "hparams" in state:  # older checkpoints do not say
        _check_hparams(last, state["hparams"], prepared.every_hparam, prepared.method_class.defaults)
    saved = state.get("run", {})
    for key, value in prepared.run_config().items():
        if key in saved and _plain(saved[key]) != _plain(value):
            raise UsageError(f"{last} is a run with {key} {saved[key]!r}, not {value!r}; pass the same "
                             "options to resume it, or delete its folder to start again")
    if state["step"] > prepared.steps:
        raise UsageError(f"{last} is at step {state['step']}, past --steps {prepared.steps}; pass the "
                         "same --steps to resume it, or delete its folder to start again")


def run(cfg: RunConfig, resume: bool = False, log=print, progress=None) -> Path:
    """Train, select, evaluate and write the result record; returns the record's path."""
    prepared = prepare(cfg, resume)
    if prepared.done:
        log(f"{prepared.cfg.record_path()} exists; nothing to resume")
        return prepared.cfg.record_path()
    with environment.torch_threads(prepared.threads):
        return _run(prepared, resume, log, progress)


def _plain(value: Any) -> Any:
    """``value`` as JSON gives it back (tuples become lists), for comparing with a record."""
    return json.loads(json.dumps(value))


def as_requested(recorded: dict[str, Any], expected: dict[str, Any],
                 method_defaults: dict[str, Any]) -> dict[str, Any]:
    """A run's recorded hyperparameters as they were asked for: a name the run lacks was added to the
    method after it (it ran with the method's default), and a hyperparameter the task resolves
    (few-shot ``references=0``: the dataset's default) is compared by ``<name>_requested``."""
    recorded = _plain({**method_defaults, **recorded})
    return recorded | {k: recorded[f"{k}_requested"] for k in expected if f"{k}_requested" in recorded}


def _check_hparams(path: Path, recorded: dict[str, Any], expected: dict[str, Any],
                   method_defaults: dict[str, Any]) -> None:
    """Refuse to skip over (or resume from) a run made with other hyperparameters than ``expected``
    (every hyperparameter, `_plain`), compared as they were asked for (`as_requested`)."""
    recorded = as_requested(recorded, expected, method_defaults)
    changed = [f"{k} {recorded[k]!r} -> {v!r}" for k, v in sorted(expected.items()) if recorded[k] != v]
    if changed:
        raise UsageError(f"{path} was made with other hyperparameters ({', '.join(changed)}); "
                         "delete it to run again")


def _run(prepared: Prepared, resume: bool, log, progress) -> Path:
    cfg, device = prepared.cfg, prepared.device
    bench, entry, method_class, plan = prepared.bench, prepared.entry, prepared.method_class, prepared.plan
    steps, eval_every, eval_bench = prepared.steps, prepared.eval_every, prepared.eval_bench
    ckpt_dir = cfg.checkpoint_dir()
    defaults = {**method_class.defaults, **entry.defaults.get(cfg.dataset, {})}
    hparams, every_hparam = prepared.hparams, prepared.every_hparam

    dataset = ensure_dataset(bench, cfg.preset, log)
    eval_data = ensure_dataset(eval_bench, cfg.preset, log) if eval_bench is not None else None
    task: Task = prepared.task_class(bench, dataset, plan, eval_bench, eval_data)
    log(f"{dataset.card.name}: " + ", ".join(f"{s} {dataset.num_rows(s)}" for s in dataset.splits)
        + " samples")
    spec = task.spec
    torch.manual_seed(cfg.seed)
    try:
        method: Method = method_class(spec, hparams, cfg.seed, device, precision=prepared.precision)
    except ValueError as exc:  # an unknown or invalid hyperparameter
        raise UsageError(f"{cfg.method}: {exc}") from exc
    info = task.metric_info()
    higher = info[bench.headline]["higher_is_better"]
    tie_higher = info[bench.tiebreak]["higher_is_better"] if bench.tiebreak else True

    # validation: [step, headline on val_ic] at every validation, the record's "validation" curve
    state: dict[str, Any] = {"step": 0, "best_score": None, "best_step": None, "train_seconds": 0.0,
                             "validation": [], "hparams": every_hparam, "run": _plain(prepared.run_config())}
    last, best = ckpt_dir / "last.pt", ckpt_dir / "best.pt"
    if resume and last.exists():
        saved = torch.load(last, weights_only=True)
        method.load_state_dict(saved["method"])
        torch.set_rng_state(saved["torch_rng"])
        # older checkpoints hold no curve, hyperparameters or run config (`_check_checkpoint`)
        state = {"validation": [], "hparams": every_hparam, "run": _plain(prepared.run_config()),
                 **saved["state"]}
        log(f"resuming {cfg.method} on {cfg.dataset} seed {cfg.seed} at step {state['step']}")
    ckpt_dir.mkdir(parents=True, exist_ok=True)

    def checkpoint() -> None:
        _save(last, {"method": method.state_dict(), "torch_rng": torch.get_rng_state(), "state": state})

    episodes = task.train_episodes(cfg.seed, steps, state["step"])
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
                    scores = task.evaluate(method, "val_ic", device)
                    value = (scores[bench.headline], scores.get(bench.tiebreak) if bench.tiebreak else None)
                    state["validation"].append([state["step"], float(value[0])])
                    if progress is not None:
                        progress.validated(state["step"], float(value[0]))
                    if _better_checkpoint(value, (state["best_score"], state.get("best_tiebreak")),
                                          (higher, tie_higher)):
                        state["best_score"], state["best_tiebreak"] = value
                        state["best_step"] = state["step"]
                        _save(best, {"method": method.state_dict()})
                    # a crash or kill -9 loses at most the steps since the last validation
                    state["train_seconds"] = time.perf_counter() - started
                    checkpoint()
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
    metrics = {s: task.evaluate(method, s, device) for s in task.eval_splits}
    if cfg.save_predictions:  # before the record: a record made with the flag has its predictions
        from benchmarks.submission import FORMATS

        fmt = FORMATS.get(bench.kind)
        fmt.write(task, dataset, cfg.predictions_path(fmt.suffix))
    extras, extra_info = task.analyses(method, device)
    if state["validation"]:
        steps_at, scores_at = zip(*state["validation"], strict=True)
        extras.setdefault("curves", {})["validation"] = {
            "metric": bench.headline, "x": list(steps_at), "splits": {"val_ic": list(scores_at)}}
    metric_info = task.metric_info() | extra_info
    if eval_data is not None:
        extras["eval_dataset"] = {"dataset": cfg.eval_dataset, "fingerprint": eval_data.card.fingerprint}
    flags_on = [f for f, on in cfg.flags().items() if on]
    record = {
        "schema_version": SCHEMA_VERSION,
        "method": cfg.method, "method_version": type(method).version,
        "dataset": cfg.dataset, "recipe": dataset.card.recipe,
        "recipe_version": dataset.card.recipe_version, "variant": dataset.card.config.get("variant"),
        "preset": cfg.preset, "fingerprint": dataset.card.fingerprint,
        "seed": cfg.seed, "config": {**method.hparams, "steps": steps, "eval_every": eval_every,
                                     "best_step": state["best_step"], "threads": torch.get_num_threads(),
                                     "precision": prepared.precision,
                                     **plan.config, **task.record_config},
        "steps": steps, "metrics": metrics, "headline": bench.headline, "metric_info": metric_info,
        "train_seconds": round(state["train_seconds"], 3),
        "eval_seconds": round(time.perf_counter() - eval_start, 3),
        "device": environment.device_name(device), "hardware": environment.machine(),
        "software": environment.versions(), "git_commit": environment.git_commit(),
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "created_by": f"mvsuite {environment.versions().get('mvsuite', '?')}",
        "label": run_label(cfg.method, method_class.describe, method.hparams, defaults, cfg.hparams,
                           flags_on, prepared.precision),
        **extras,
    }
    cfg.record_path().parent.mkdir(parents=True, exist_ok=True)
    write_record(ResultRecord(**record), cfg.record_path())
    return cfg.record_path()
