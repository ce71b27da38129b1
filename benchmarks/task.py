"""The task-kind extension point: what the runner needs of a kind of benchmark task.

A kind (image regression, 6D pose, and later grasping or object discovery) is a package under
``benchmarks/`` whose `Task` class is registered in `TASKS` by the name a `BenchmarkDataset`'s
``kind`` gives. The runner knows this protocol and never a kind: a new kind is a new folder, one
`TASKS.register` line, and its datasets and methods in `benchmarks.registry`
(``docs/extending.md`` walks through one).

A run goes: ``Task.plan`` (class method: the study flags and the method's hyperparameters checked,
no data read; a usage error here comes before any dataset is made), ``Task(bench, dataset, plan,
eval_bench, eval_dataset)`` (indexes of the splits and the method's `TaskSpec`),
``train_episodes`` (seeded training batches), ``evaluate`` on ``val_ic`` for selection and on
``eval_splits`` for the record, and ``analyses`` (record fields beyond the metrics).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

from generators.errors import UsageError
from generators.registry import Registry

if TYPE_CHECKING:
    import torch

    from baselines.api import Method, TaskSpec
    from benchmarks.registry import BenchmarkDataset
    from generators.dataset import Dataset

# The study flags of `mvbench run` (data augmentation, task augmentation, meta-regularisation, domain
# randomisation): RunConfig fields; each kind's `Task.plan` says which apply to a dataset.
STUDY_FLAGS = ("da", "ta", "mr", "dr")
EVAL_SPLITS = ("val_ic", "test_ic", "test_cc")
TEST_SPLITS = ("test_ic", "test_cc")


@dataclass(frozen=True)
class Plan:
    """The resolved study flags of one run (``--da``, ``--ta``, ...): which are on, the method
    hyperparameters they set, and what the record's config says of them."""

    flags: dict[str, bool] = field(default_factory=dict)
    hparams: dict[str, Any] = field(default_factory=dict)
    config: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class NoOptions:
    """The options of a kind that has none beyond `BenchmarkDataset`'s fields."""


class Task(Protocol):
    """One benchmark dataset of a kind, opened for a run."""

    default_threads: ClassVar[int | None]  # torch CPU threads without --threads (None: torch's)
    Options: ClassVar[type]  # a frozen dataclass: the kind's entries of `BenchmarkDataset.options`
    spec: TaskSpec  # what the method is built for

    @classmethod
    def plan(cls, bench: BenchmarkDataset, flags: dict[str, bool], steps: int,
             method_defaults: dict[str, Any], overrides: dict[str, Any], preset: str,
             eval_bench: BenchmarkDataset | None) -> Plan:
        """The flags checked against what the dataset supports, and every other usage error that
        needs no data (a `UsageError`); ``eval_bench`` is ``--eval-dataset``'s, if any."""
        ...

    def __init__(self, bench: BenchmarkDataset, dataset: Dataset, plan: Plan,
                 eval_bench: BenchmarkDataset | None = None, eval_dataset: Dataset | None = None) -> None:
        """``eval_dataset`` (``--eval-dataset``): the test splits come from it, validation (and so
        model selection) stays on ``dataset``."""
        ...

    def train_episodes(self, seed: int, steps: int, start: int) -> torch.utils.data.Dataset:
        """Map-style: item i is the batch of training step ``start + i``, a function of (seed, step)."""
        ...

    @property
    def eval_splits(self) -> list[str]:
        """The splits the record holds metrics of (``val_ic`` and the test splits there are)."""
        ...

    @property
    def record_config(self) -> dict[str, Any]:
        """What the record's config says of the evaluation protocol. A key that overwrites a
        hyperparameter with its resolved value (few-shot ``references``) must come with
        ``<name>_requested`` in the plan's config, which the runner compares on ``--resume``."""
        ...

    def evaluate(self, method: Method, split: str, device: str) -> dict[str, float]:
        """Every metric of the dataset on the fixed episodes of ``split``."""
        ...

    def metric_info(self) -> dict[str, dict[str, Any]]:
        """metric -> ``{"higher_is_better", "label"}`` for the metrics `evaluate` returns."""
        ...

    def analyses(self, method: Method, device: str) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        """Record fields beyond the metrics (curves, clustering, per-category tables) and the
        metric_info of any metric they hold; called once, after the test splits' `evaluate`."""
        ...


TASKS: Registry[type[Task]] = Registry("task kind")
TASKS.register("regression", "benchmarks.regression.task:RegressionTask")
TASKS.register("pose", "benchmarks.pose.task:PoseTask")
TASKS.register("discovery", "benchmarks.discovery.task:DiscoveryTask")
TASKS.register("grasp", "benchmarks.grasp.task:GraspTask")
TASKS.register("fewshot-pose", "benchmarks.fewshot.task:FewShotTask")


def options_of(task: type[Task], bench: BenchmarkDataset) -> Any:
    """``bench.options`` as the kind's `Task.Options`; an entry the kind does not have is an error."""
    try:
        return task.Options(**bench.options)
    except TypeError as exc:
        raise UsageError(f"benchmark dataset {bench.name!r} has options its kind {bench.kind!r} does not "
                         f"take: {exc}") from exc


def no_study_flags(bench: BenchmarkDataset, flags: dict[str, bool]) -> Plan:
    """`Task.plan` of a kind without study flags: any flag that is on is a usage error."""
    for flag, on in flags.items():
        if on:
            raise UsageError(f"--{flag} does not apply to dataset {bench.name!r} (it has: none)")
    return Plan({f: False for f in flags})


def require_splits(dataset: Dataset, *names: str) -> None:
    missing = [s for s in names if s not in dataset.splits]
    if missing:
        raise UsageError(f"{dataset.card.name} needs {' and '.join(names)} splits (it has no {missing[0]})")
