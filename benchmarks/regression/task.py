"""The image-regression kind (chapter 3): a task is one object, a sample an image and its label
(a pixel position, an azimuth, a quaternion, a normalised angle). Training batches carry the
study's augmentation hooks; the record gets the error against context size and, for methods with
task representations, their clustering by category (`benchmarks.regression.analyses`).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch

from baselines.api import Method, TaskSpec
from benchmarks.metrics import HIGHER_IS_BETTER, METRICS
from benchmarks.registry import BenchmarkDataset
from benchmarks.regression import augmentations
from benchmarks.regression.analyses import cluster_metric_info, cluster_tasks, context_curve
from benchmarks.regression.episodes import TrainEpisodes, eval_batches
from benchmarks.task import EVAL_SPLITS, TEST_SPLITS, NoOptions, Plan, require_splits
from benchmarks.task_index import TaskIndex
from generators.dataset import Dataset
from generators.errors import UsageError


def score(bench: BenchmarkDataset, pred: np.ndarray, target: np.ndarray) -> dict[str, float]:
    """Every metric of the dataset over all target samples (arrays of shape (N, D))."""
    out = {}
    for name in bench.metrics:
        value = np.asarray(METRICS.get(name)(pred, target), dtype=np.float64)
        out[name] = float(value.mean())
    return out


def predict(method: Method, bench: BenchmarkDataset, index: TaskIndex, device: str,
            draws: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(predictions, labels), each (N, D), of the targets of ``draws`` fixed draws of every task of
    ``index``, in the order of `benchmarks.regression.episodes.eval_rows`."""
    preds, targets = [], []
    with torch.no_grad():
        for batch in eval_batches(index, bench.eval_context, bench.targets, bench.tasks_per_batch, draws):
            batch = batch.to(device)
            preds.append(method.predict(batch).reshape(-1, batch.target_y.shape[-1]).cpu().numpy())
            targets.append(batch.target_y.reshape(-1, batch.target_y.shape[-1]).cpu().numpy())
    return np.concatenate(preds), np.concatenate(targets)


def evaluate(method: Method, bench: BenchmarkDataset, index: TaskIndex, device: str,
             draws: int = 1) -> dict[str, float]:
    """Every metric over the targets of ``draws`` fixed draws of every task of ``index``."""
    return score(bench, *predict(method, bench, index, device, draws))


class RegressionTask:
    default_threads: ClassVar[int | None] = None
    Options: ClassVar[type] = NoOptions

    @classmethod
    def plan(cls, bench: BenchmarkDataset, flags: dict[str, bool], steps: int,
             method_defaults: dict[str, Any], overrides: dict[str, Any],
             preset: str, eval_bench: BenchmarkDataset | None) -> Plan:  # noqa: ARG003
        return augmentations.plan(bench.name, flags, steps, method_defaults, overrides)

    def __init__(self, bench: BenchmarkDataset, dataset: Dataset, plan: Plan,
                 eval_bench: BenchmarkDataset | None = None, eval_dataset: Dataset | None = None) -> None:
        require_splits(dataset, "train", "val_ic")
        self.bench, self.plan = bench, plan
        self.conventions = dataset.card.labels.get(bench.label, {})
        self.indexes = {s: TaskIndex(dataset, s, bench.inputs, bench.label, bench.task_key)
                        for s in ("val_ic",)}
        tests, other = (eval_dataset, eval_bench) if eval_dataset is not None else (dataset, bench)
        for s in TEST_SPLITS:
            if s in tests.splits:
                self.indexes[s] = TaskIndex(tests, s, other.inputs, other.label, other.task_key)
        train_inputs = augmentations.train_inputs(bench.name, bench.inputs, plan)
        self.indexes["train"] = TaskIndex(dataset, "train", train_inputs, bench.label, bench.task_key)
        val = self.indexes["val_ic"]
        sample = val.inputs_of(val.tasks[0][:1])[0]  # not train's: DR trains on other columns
        self.spec = TaskSpec(tuple(sample.shape), self.indexes["train"].labels.shape[1], bench.label_kind,
                             bench.label_period)
        if eval_dataset is not None:
            self._check_eval(other)
        self.predictions: dict[str, np.ndarray] = {}  # split -> its last evaluation's (N, D) predictions

    def _check_eval(self, other: BenchmarkDataset) -> None:
        """A test set of another dataset must feed the method what it was built for."""
        for split in TEST_SPLITS:
            if split not in self.indexes:
                continue
            index = self.indexes[split]
            shape = index.inputs_of(index.tasks[0][:1])[0].shape
            spec = (self.spec.input_shape, self.spec.label_dim, self.spec.label_kind)
            if (tuple(shape), index.labels.shape[1], other.label_kind) != spec:
                raise UsageError(f"--eval-dataset {other.name}: its {split} samples are {tuple(shape)} "
                                 f"with {index.labels.shape[1]}-d {other.label_kind} labels; "
                                 f"{self.bench.name} trains on {self.spec.input_shape} with "
                                 f"{self.spec.label_dim}-d {self.spec.label_kind} labels")

    def train_episodes(self, seed: int, steps: int, start: int) -> torch.utils.data.Dataset:
        b = self.bench
        return TrainEpisodes(self.indexes["train"], seed, steps, b.tasks_per_batch, b.context_range,
                             b.targets, hooks=augmentations.hooks(b.name, self.plan, seed, self.conventions),
                             start=start)

    @property
    def eval_splits(self) -> list[str]:
        return [s for s in EVAL_SPLITS if s in self.indexes]

    def evaluate(self, method: Method, split: str, device: str) -> dict[str, float]:
        # validation (model selection, every eval_every steps) scores one draw; the tests, eval_draws
        draws = self.bench.eval_draws if split in TEST_SPLITS else 1
        preds, labels = predict(method, self.bench, self.indexes[split], device, draws)
        self.predictions[split] = preds  # `mvbench run --save-predictions` writes the test splits'
        return score(self.bench, preds, labels)

    @property
    def record_config(self) -> dict[str, Any]:
        return {"eval_draws": self.bench.eval_draws}

    def metric_info(self) -> dict[str, dict[str, Any]]:
        return {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": m} for m in self.bench.metrics}

    def analyses(self, method: Method, device: str) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        tests = {s: self.indexes[s] for s in TEST_SPLITS if s in self.indexes}
        curve = context_curve(method, self.bench, tests, device)
        clustering = cluster_tasks(method, self.bench, tests, device)
        extras = {"curves": {"context_size": curve} if curve is not None else {}, "clustering": clustering}
        return extras, cluster_metric_info() if clustering is not None else {}
