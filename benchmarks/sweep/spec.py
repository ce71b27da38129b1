"""A sweep spec (TOML, ``benchmarks/sweeps/*.toml``) and its expansion into `RunConfig`s.

A spec names where the records go (``out``) and are published (``publish``), the preset, the seeds,
the torch threads, the training steps and precision per (dataset, method), and a ``[[grid]]`` of
configurations: a dataset, a method, study flags and hyperparameters, where a list of values is an
axis of the grid (the first axis written is the outermost). Runs come seed-major: seed 0 of every
configuration first, in the order the grid is written, so that one seed of every table exists early.

Only the shape of the spec is checked here; whether a method, dataset or hyperparameter exists is
`benchmarks.runner.prepare`'s to say, as for `mvbench run`.
"""

from __future__ import annotations

import itertools
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from benchmarks.runner import RunConfig
from benchmarks.task import STUDY_FLAGS
from generators.errors import UsageError

PRESETS = ("tiny", "small", "paper")
_TOP = {"out", "publish", "preset", "seeds", "threads", "jobs", "precision", "steps", "device", "grid"}
_ENTRY = {"dataset", "method", "hparams", "flags", "eval_dataset"}


@dataclass(frozen=True)
class Spec:
    path: str
    out: str
    publish: str | None  # a leaderboard folder: records go to <publish>/results, tables to <publish>
    preset: str
    seeds: tuple[int, ...]
    threads: int | None
    jobs: int
    device: str
    steps: Any  # an int, or dataset -> (int, or method -> int); absent: the method's default
    precision: Any  # "fp32" | "bf16" | "auto", or a table of them as for steps
    grid: tuple[dict[str, Any], ...]


def load_spec(path: str | Path) -> Spec:
    """Read and check a spec file; every mistake is a one-line `UsageError`."""
    try:
        data = tomllib.loads(Path(path).read_text())
    except FileNotFoundError as exc:
        raise UsageError(f"no such sweep spec: {path}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise UsageError(f"cannot read sweep spec {path}: {exc}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"{path} is not valid TOML: {exc}") from exc
    where = str(path)
    _known_keys(where, data, _TOP)
    if "out" not in data:
        raise UsageError(f"{where}: needs out = \"FOLDER\" (where the records and checkpoints go)")
    seeds = data.get("seeds", [0])
    if (not isinstance(seeds, list) or not seeds or not all(_is_int(s) and s >= 0 for s in seeds)
            or len(set(seeds)) != len(seeds)):
        raise UsageError(f"{where}: seeds must be a list of distinct integers >= 0, got {seeds!r}")
    preset = data.get("preset", "tiny")
    if preset not in PRESETS:
        raise UsageError(f"{where}: preset must be one of {', '.join(PRESETS)}, got {preset!r}")
    for key in ("out", "publish", "device"):
        if key in data and not (isinstance(data[key], str) and data[key]):
            raise UsageError(f"{where}: {key} must be a non-empty string, got {data[key]!r}")
    threads, jobs = data.get("threads"), data.get("jobs", 1)
    if threads is not None and not (_is_int(threads) and threads >= 1):
        raise UsageError(f"{where}: threads must be an integer >= 1, got {threads!r}")
    if not (_is_int(jobs) and jobs >= 1):
        raise UsageError(f"{where}: jobs must be an integer >= 1, got {jobs!r}")
    grid = data.get("grid", [])
    if not isinstance(grid, list) or not all(isinstance(e, dict) for e in grid):
        raise UsageError(f"{where}: grid must be [[grid]] tables")
    for i, entry in enumerate(grid):
        _check_entry(f"{where}: grid entry {i + 1}", entry)
    return Spec(where, data["out"], data.get("publish"), preset, tuple(seeds), threads, jobs,
                data.get("device", "auto"), data.get("steps"), data.get("precision", "fp32"), tuple(grid))


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _known_keys(where: str, table: dict[str, Any], known: set[str]) -> None:
    unknown = sorted(set(table) - known)
    if unknown:
        raise UsageError(f"{where}: unknown key {unknown[0]!r} (known: {', '.join(sorted(known))})")


def _check_entry(where: str, entry: dict[str, Any]) -> None:
    _known_keys(where, entry, _ENTRY)
    for key in ("dataset", "method"):
        if not isinstance(entry.get(key), str):
            raise UsageError(f"{where}: needs {key} = \"NAME\"")
    if "eval_dataset" in entry and not isinstance(entry["eval_dataset"], str):
        raise UsageError(f"{where}: eval_dataset must be a dataset name")
    flags = entry.get("flags", [])
    if not isinstance(flags, list) or any(f not in STUDY_FLAGS for f in flags):
        raise UsageError(f"{where}: flags must be a list of {', '.join(STUDY_FLAGS)}, got {flags!r}")
    hparams = entry.get("hparams", {})
    if not isinstance(hparams, dict):
        raise UsageError(f"{where}: hparams must be a table, e.g. hparams = {{aggregator = [\"mean\"]}}")
    for key, values in hparams.items():
        if isinstance(values, list) and not values:
            raise UsageError(f"{where}: hyperparameter {key!r} has no values: the grid is empty")


def per_run(spec: Spec, setting: str, dataset: str, method: str) -> Any:
    """A setting given for all runs, per dataset, or per dataset and method (None: not given)."""
    value = getattr(spec, setting)
    if isinstance(value, dict):
        value = value.get(dataset)
        if isinstance(value, dict):
            value = value.get(method)
    return value


def _configurations(entry: dict[str, Any]) -> list[dict[str, Any]]:
    """The hyperparameters of each configuration of a grid entry: lists are axes, outermost first."""
    hparams = entry.get("hparams", {})
    axes = [(k, v) for k, v in hparams.items() if isinstance(v, list)]
    fixed = {k: v for k, v in hparams.items() if not isinstance(v, list)}
    return [{**fixed, **dict(zip([k for k, _ in axes], values, strict=True))}
            for values in itertools.product(*(v for _, v in axes))]


def expand(spec: Spec, threads: int | None = None) -> list[RunConfig]:
    """Every run of the spec, seed 0 of every configuration first; ``threads`` overrides the spec's."""
    runs = []
    for seed in spec.seeds:
        for entry in spec.grid:
            dataset, method = entry["dataset"], entry["method"]
            steps = per_run(spec, "steps", dataset, method)
            precision = per_run(spec, "precision", dataset, method) or "fp32"
            if steps is not None and not _is_int(steps):
                raise UsageError(f"{spec.path}: steps for {method} on {dataset} must be an integer, "
                                 f"got {steps!r}")
            if not isinstance(precision, str):
                raise UsageError(f"{spec.path}: precision for {method} on {dataset} must be a string")
            flags = {f: f in entry.get("flags", []) for f in STUDY_FLAGS}
            for hparams in _configurations(entry):
                cfg = RunConfig(method, dataset, spec.preset, seed, steps, device=spec.device, out=spec.out,
                                hparams=hparams, eval_dataset=entry.get("eval_dataset"),
                                threads=threads if threads is not None else spec.threads,
                                precision=precision, **flags)
                runs.append(cfg)
    if not runs:
        raise UsageError(f"{spec.path}: the grid is empty (add [[grid]] entries with a dataset and a method)")
    return runs


def run_id(cfg: RunConfig) -> str:
    """``<variant>/<dataset>-<preset>/seed-<n>``: the record's path under ``out``, what --only matches."""
    return str(cfg.record_path().relative_to(cfg.out).with_suffix(""))
