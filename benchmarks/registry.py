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
    label_kind: str  # vector | angle | quaternion | binary (see baselines.api.TaskSpec)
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

TAU = 2 * 3.141592653589793

# The thesis' image-regression benchmarks (chapter 3). Fingerprints are of seed 0 on the pinned
# software (requirements/constraints.txt); a recipe change bumps its version and these on purpose.
DATASETS.register("distractor", BenchmarkDataset(
    "distractor", "distractor", inputs=("image",), label="centre", label_kind="vector",
    metrics=("pixel_err",), headline="pixel_err",
    fingerprints={"tiny": "4c52e60cfd3287fd10e2f28fe9a3fead0b7e8c0b2dcf2433a33522702619246e"}))
DATASETS.register("shapenet1d", BenchmarkDataset(
    "shapenet1d", "shapenet1d", inputs=("image",), label="azimuth", label_kind="angle", label_period=TAU,
    metrics=("angular_err_deg", "cos_sin_loss"), headline="angular_err_deg",
    fingerprints={"tiny": "e6115525b86736a2601a2b8a0b8a420e477fdfea0e054177d2d4d0d4a10e67c2"}))
DATASETS.register("shapenet2d", BenchmarkDataset(
    "shapenet2d", "shapenet2d", inputs=("image",), label="quaternion", label_kind="quaternion",
    metrics=("quat_loss",), headline="quat_loss",
    fingerprints={"tiny": "2eea22a3e26e5f1d84d6f45f94484ebdc3c04ef21661ec051aa5bb68c4ab7939"}))
DATASETS.register("pascal1d", BenchmarkDataset(
    "pascal1d", "pascal1d", inputs=("image",), label="azimuth_norm", label_kind="vector",
    metrics=("mse",), headline="mse",
    fingerprints={"tiny": "525d2b78dcf3b0b7731d65e547b648c7d0575fc1c48d5746e9b6298eb395409f"}))
# MCMS, Letters, Bottles and the object-discovery sets register here as their recipes land.
METHODS.register("context-mean", MethodEntry(
    "context-mean", "baselines.context_mean:ContextMean", datasets=("*",), steps=1))
IMAGE_REGRESSION = ("distractor", "shapenet1d", "shapenet2d", "pascal1d")
METHODS.register("cnp", MethodEntry(
    "cnp", "baselines.cnp:CNP", datasets=IMAGE_REGRESSION,
    defaults={"distractor": {"label_scale": "image"},  # pixels -> [0, 1]
              "pascal1d": {"label_scale": 10.0},  # azimuth_norm in [0, 10)
              "shapenet1d": {"temperature": 0.07},  # the thesis' best FCL temperatures
              "shapenet2d": {"temperature": 0.007}},
    smoke={"dim": 32, "width": 8, "label_embedding": 8, "heads": 2, "fcl_weight": 0.5},
    steps=500))
# MAML adapts only its head by default here: full second-order MAML at 128x128 costs ~38 s per
# 10-task step on 2 CPU cores (see benchmarks/PERF.md); `--hparam adapt=all` is the thesis' MAML.
METHODS.register("maml", MethodEntry(
    "maml", "baselines.maml:MAML", datasets=IMAGE_REGRESSION,
    defaults={"distractor": {"adapt": "head", "pixel_labels": True}, "shapenet1d": {"adapt": "head"},
              "shapenet2d": {"adapt": "head"}, "pascal1d": {"adapt": "head"}},
    smoke={"inner_steps": 1, "width": 8, "feature_dim": 16, "hidden": 16},
    steps=500))


def methods_for(dataset: str) -> list[str]:
    return [m for m in METHODS.names() if {"*", dataset} & set(METHODS.get(m).datasets)]
