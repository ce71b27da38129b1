"""What can be benchmarked: datasets (with pinned fingerprints) and methods (with defaults).

A benchmark dataset is a recipe (and variant) at a preset, the columns an episode reads, its
metrics and headline, and the fingerprint each preset must reproduce: generation is deterministic,
so a changed fingerprint means a changed recipe, which must bump the recipe version and the pinned
value on purpose. Methods are lazy ``"module:attr"`` references, so ``mvbench list`` imports no
torch.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from generators.registry import Registry


@dataclass(frozen=True)
class BenchmarkDataset:
    name: str
    recipe: str  # a name in generators.datasets.RECIPES, or "module:Class"
    inputs: tuple[str, ...]  # image columns fed to the model
    label: str  # the label column
    label_kind: str  # vector | angle | binary (see baselines.api.TaskSpec)
    metrics: tuple[str, ...]  # names in benchmarks.metrics.METRICS
    headline: str
    fingerprints: dict[str, str] = field(default_factory=dict)  # preset -> pinned fingerprint
    config: dict[str, Any] = field(default_factory=dict)  # recipe fields beyond the preset
    label_period: float | None = None
    task_key: tuple[str, ...] = ("category", "object")  # a task is one object
    context_range: tuple[int, int] = (2, 15)  # K is drawn from this range per training batch
    eval_context: int = 10  # K of the fixed evaluation episodes
    targets: int = 15  # target samples per task
    tasks_per_batch: int = 10
    seed: int = 0  # the dataset seed behind the pinned fingerprints


@dataclass(frozen=True)
class MethodEntry:
    name: str
    ref: str  # "module:Class", a baselines.api.Method subclass
    datasets: tuple[str, ...]  # the benchmark datasets it is run on
    defaults: dict[str, dict[str, Any]] = field(default_factory=dict)  # dataset -> hyperparameters
    smoke: dict[str, Any] = field(default_factory=dict)  # hyperparameters of the few-step test
    steps: int = 1000  # default training steps


DATASETS: Registry[BenchmarkDataset] = Registry("benchmark dataset")
METHODS: Registry[MethodEntry] = Registry("method")

# Image-regression and pose datasets register here as their recipes land (issues 4, 5, 6, 7).
METHODS.register("context-mean", MethodEntry(
    "context-mean", "baselines.context_mean:ContextMean", datasets=("*",), steps=1))


def methods_for(dataset: str) -> list[str]:
    return [m for m in METHODS.names() if {"*", dataset} & set(METHODS.get(m).datasets)]
