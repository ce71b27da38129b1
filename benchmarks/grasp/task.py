"""The grasping kind (thesis chapter 7, Letters and Bottles): a task is one object, a sample one
grasp trial of it (`benchmarks.grasp.episodes`).

Scores: the grasp error rate (Eq. 7.3) at K = ``eval_context`` context grasps on every split (the
headline; ``val_ic`` selects the checkpoint), its curve against K = 0 ... 20 on the test splits
(figures 7.7-7.9), and on the test splits the closed-loop grasp accuracy (Eq. 7.4) in each object's
own simulator, with a fixed random context (``grasp_accuracy``) and an accumulated one
(``grasp_accuracy_accumulated``; `benchmarks.grasp.closed_loop`). Where the dataset's option
``cross_engine`` names another simulator (Bottles: pybullet), the closed loop runs a second time
with every test object rebuilt there, both contexts (``grasp_accuracy_cross``,
``grasp_accuracy_cross_accumulated``): the model trained on one engine's trials, executed in
another (cross-simulator transfer, the thesis' sim-to-real analogue).

``mvbench run --eval-dataset`` takes the test splits from another grasp dataset (DexNet trained on
``letters-homogeneous``, tested on ``letters``: the thesis' pretrained DexNet); validation stays on
the training dataset.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch

from baselines.api import Method, TaskSpec
from benchmarks.grasp.closed_loop import run_closed_loop
from benchmarks.grasp.episodes import GraspIndex, GraspTrainEpisodes, largest_context
from benchmarks.grasp.evaluate import error_rates, predict_scores
from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.metrics.grasping import grasp_error_rate
from benchmarks.registry import BenchmarkDataset
from benchmarks.task import EVAL_SPLITS, TEST_SPLITS, Plan, no_study_flags, options_of, require_splits
from generators.dataset import Dataset
from generators.errors import UsageError

LABELS = {"grasp_error_rate": "error rate", "grasp_accuracy": "closed-loop accuracy",
          "grasp_accuracy_accumulated": "closed-loop accuracy (accumulated)",
          "grasp_accuracy_cross": "closed-loop accuracy in {engine}",
          "grasp_accuracy_cross_accumulated": "closed-loop accuracy in {engine} (accumulated)"}
CLOSED_LOOP = ("grasp_accuracy", "grasp_accuracy_accumulated")
CROSS = ("grasp_accuracy_cross", "grasp_accuracy_cross_accumulated")


@dataclass(frozen=True)
class GraspOptions:
    """The grasp kind's entries of `BenchmarkDataset.options`."""

    max_context: int = 20  # the largest K of the error-against-context curve (the thesis' 20)
    closed_loop_context: int = 5  # recorded trials in the closed loop's fixed context
    candidates: int = 20  # freshly sampled candidates scored per closed-loop trial
    # another simulator the closed loop also runs in, on the test objects rebuilt there ("": none;
    # `generators.physics.engines` says which engine builds which objects)
    cross_engine: str = ""

    def __post_init__(self) -> None:
        from generators.physics.engines import ENGINES

        if self.max_context < 0 or self.closed_loop_context < 0 or self.candidates < 1:
            raise UsageError("grasp options: max_context and closed_loop_context must be at least 0 and "
                             f"candidates at least 1, got {self}")
        if self.cross_engine and self.cross_engine not in ENGINES:
            raise UsageError(f"grasp option cross_engine: unknown simulator {self.cross_engine!r} "
                             f"(choose from: {', '.join(ENGINES)})")


class GraspTask:
    # one thread: the 32x32 networks' ops are small (benchmarks/PERF.md, "grasping methods")
    default_threads: ClassVar[int | None] = 1
    Options: ClassVar[type] = GraspOptions

    @classmethod
    def plan(cls, bench: BenchmarkDataset, flags: dict[str, bool], steps: int,  # noqa: ARG003
             method_defaults: dict[str, Any], overrides: dict[str, Any],  # noqa: ARG003
             preset: str, eval_bench: BenchmarkDataset | None) -> Plan:  # noqa: ARG003
        options = options_of(GraspTask, bench)
        if options.cross_engine:
            _check_cross_engine(bench.recipe, options.cross_engine)
        if any(m in bench.metrics for m in CROSS) and not options.cross_engine:
            raise UsageError(f"benchmark dataset {bench.name!r} lists {', '.join(CROSS)} but names no "
                             "cross_engine option")
        return no_study_flags(bench, flags)

    def __init__(self, bench: BenchmarkDataset, dataset: Dataset, plan: Plan,  # noqa: ARG002
                 eval_bench: BenchmarkDataset | None = None, eval_dataset: Dataset | None = None) -> None:
        require_splits(dataset, "train", "val_ic")
        self.bench, self.options = bench, options_of(GraspTask, bench)
        self.indexes = {s: GraspIndex(dataset, s, bench.task_key) for s in ("train", "val_ic")}
        tests, other = (eval_dataset, eval_bench) if eval_dataset is not None else (dataset, bench)
        for s in TEST_SPLITS:
            if s in tests.splits:
                self.indexes[s] = GraspIndex(tests, s, other.task_key)
        if self.options.cross_engine and eval_dataset is not None:  # its objects must build there too
            try:
                _check_cross_engine(tests.card.recipe, self.options.cross_engine)
            except UsageError as exc:
                raise UsageError(f"--eval-dataset {other.name}: {bench.name}'s closed loop also runs in "
                                 f"{self.options.cross_engine} ({exc})") from exc
        shapes = {s: index.crop_shape for s, index in self.indexes.items()}
        if len(set(shapes.values())) > 1:
            raise UsageError(f"--eval-dataset {other.name}: its crops are {shapes}, not all alike")
        self.spec = TaskSpec(tuple(shapes["train"]), 1, "binary")
        self.curves: dict[str, list[float]] = {}
        self.sizes: list[int] = []
        self.per_trial: dict[str, list[float]] = {}
        self.per_trial_cross: dict[str, list[float]] = {}
        # split -> its last evaluation's scores at K = eval_k()[0] (`mvbench run --save-predictions`)
        self.predictions: dict[str, np.ndarray] = {}

    def train_episodes(self, seed: int, steps: int, start: int) -> torch.utils.data.Dataset:
        b = self.bench
        return GraspTrainEpisodes(self.indexes["train"], seed, steps, b.tasks_per_batch, b.context_range,
                                  b.targets, start=start)

    @property
    def eval_splits(self) -> list[str]:
        return [s for s in EVAL_SPLITS if s in self.indexes]

    def _sizes(self) -> tuple[list[int], int]:
        """The K of the curve (the same on every test split) and the largest."""
        tests = [self.indexes[s] for s in self.eval_splits]
        largest = min(largest_context(index, self.options.max_context) for index in tests)
        return list(range(largest + 1)), largest

    def eval_k(self) -> tuple[int, int]:
        """(K of the error rate, the largest K): contexts the first K, targets all from the largest on,
        of each object's rows in `episodes.eval_rows`."""
        _, largest = self._sizes()
        return min(self.bench.eval_context, largest), largest

    def evaluate(self, method: Method, split: str, device: str) -> dict[str, float]:
        index, b = self.indexes[split], self.bench
        sizes, largest = self._sizes()
        k, _ = self.eval_k()
        if split not in TEST_SPLITS:  # validation, at every eval_every steps: the headline alone
            (rate,) = error_rates(method, index, [k], largest, b.tasks_per_batch, device)
            return {"grasp_error_rate": rate}
        scores_at, truth = predict_scores(method, index, sizes, largest, b.tasks_per_batch, device)
        rates = [grasp_error_rate(scores_at[size], truth) for size in sizes]
        self.sizes, self.curves[split], self.predictions[split] = sizes, rates, scores_at[k]
        scores = {"grasp_error_rate": rates[sizes.index(k)]}
        if any(m in b.metrics for m in CLOSED_LOOP):
            loop = run_closed_loop(method, index, self.options.closed_loop_context, self.options.candidates,
                                   device)
            scores |= {"grasp_accuracy": loop.accuracy("fixed"),
                       "grasp_accuracy_accumulated": loop.accuracy("accumulated")}
            self.per_trial[split] = loop.per_trial("accumulated")
        if self.options.cross_engine and any(m in b.metrics for m in CROSS):
            loop = run_closed_loop(method, index, self.options.closed_loop_context, self.options.candidates,
                                   device, engine=self.options.cross_engine)
            scores |= {"grasp_accuracy_cross": loop.accuracy("fixed"),
                       "grasp_accuracy_cross_accumulated": loop.accuracy("accumulated")}
            self.per_trial_cross[split] = loop.per_trial("accumulated")
        return {m: v for m, v in scores.items() if m in b.metrics}

    @property
    def record_config(self) -> dict[str, Any]:
        o = self.options
        return {"max_context": o.max_context, "closed_loop_context": o.closed_loop_context,
                "candidates": o.candidates, **({"cross_engine": o.cross_engine} if o.cross_engine else {})}

    def metric_info(self) -> dict[str, dict[str, Any]]:
        engine = self.options.cross_engine
        return {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": LABELS[m].format(engine=engine)}
                for m in self.bench.metrics}

    def analyses(self, method: Method, device: str) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:  # noqa: ARG002
        """The error against K and the accumulated closed loop's accuracy against the trial number,
        from the test splits' evaluations."""
        curves: dict[str, Any] = {}
        if self.curves:
            curves["context_size"] = {"metric": "grasp_error_rate", "x": self.sizes, "splits": self.curves}
        if self.per_trial:
            trials = len(next(iter(self.per_trial.values())))
            curves["closed_loop_trial"] = {"metric": "grasp_accuracy_accumulated",
                                           "x": list(range(1, trials + 1)), "splits": self.per_trial}
        if self.per_trial_cross:
            trials = len(next(iter(self.per_trial_cross.values())))
            curves["closed_loop_trial_cross"] = {"metric": "grasp_accuracy_cross_accumulated",
                                                 "x": list(range(1, trials + 1)),
                                                 "splits": self.per_trial_cross}
        return {"curves": curves}, {}


def _check_cross_engine(recipe: str, engine: str) -> None:
    """A usage error unless ``engine`` builds ``recipe``'s objects and is not its own simulator."""
    from generators.physics.engines import check_engine, engines_for

    check_engine(recipe, engine)
    if engine == engines_for(recipe)[0]:
        raise UsageError(f"grasp option cross_engine: {engine} is the {recipe} dataset's own simulator")
