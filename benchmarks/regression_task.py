"""What the runner needs from an image-regression benchmark (chapter 3): indexes, the method's input
spec, training episodes with the augmentation hooks, evaluation, and the chapter-3 analyses
(error against context size, clustering of task representations) for the record.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from baselines.api import Method, TaskSpec
from benchmarks.analyses import cluster_metric_info, cluster_tasks, context_curve
from benchmarks.augmentations import Plan
from benchmarks.episodes import TaskIndex, TrainEpisodes, eval_batches
from benchmarks.metrics import HIGHER_IS_BETTER, METRICS
from benchmarks.registry import BenchmarkDataset
from generators.dataset import Dataset
from generators.errors import UsageError

EVAL_SPLITS = ("val_ic", "test_ic", "test_cc")
TEST_SPLITS = ("test_ic", "test_cc")


def score(bench: BenchmarkDataset, pred: np.ndarray, target: np.ndarray) -> dict[str, float]:
    """Every metric of the dataset over all target samples (arrays of shape (N, D))."""
    out = {}
    for name in bench.metrics:
        value = np.asarray(METRICS.get(name)(pred, target), dtype=np.float64)
        out[name] = float(value.mean())
    return out


def evaluate(method: Method, bench: BenchmarkDataset, index: TaskIndex, device: str,
             draws: int = 1) -> dict[str, float]:
    """Every metric over the targets of ``draws`` fixed draws of every task of ``index``."""
    preds, targets = [], []
    with torch.no_grad():
        for batch in eval_batches(index, bench.eval_context, bench.targets, bench.tasks_per_batch, draws):
            batch = batch.to(device)
            preds.append(method.predict(batch).reshape(-1, batch.target_y.shape[-1]).cpu().numpy())
            targets.append(batch.target_y.reshape(-1, batch.target_y.shape[-1]).cpu().numpy())
    return score(bench, np.concatenate(preds), np.concatenate(targets))


class RegressionTask:
    def __init__(self, bench: BenchmarkDataset, dataset: Dataset, aug: Plan) -> None:
        self.bench, self.aug = bench, aug
        self.indexes = {
            s: TaskIndex(dataset, s, bench.inputs, bench.label, bench.task_key)
            for s in EVAL_SPLITS
            if s in dataset.splits
        }
        if "train" not in dataset.splits or "val_ic" not in self.indexes:
            raise UsageError(f"{dataset.card.name} needs train and val_ic splits")
        self.indexes["train"] = TaskIndex(dataset, "train", aug.train_inputs, bench.label, bench.task_key)
        sample = self.indexes["val_ic"].images(self.indexes["val_ic"].tasks[0][:1])[0]  # DR trains on others
        self.spec = TaskSpec(
            tuple(sample.shape), self.indexes["train"].labels.shape[1], bench.label_kind, bench.label_period
        )

    def train_episodes(self, seed: int, steps: int, start: int) -> torch.utils.data.Dataset:
        b = self.bench
        return TrainEpisodes(
            self.indexes["train"],
            seed,
            steps,
            b.tasks_per_batch,
            b.context_range,
            b.targets,
            hooks=self.aug.hooks,
            start=start,
        )

    @property
    def eval_splits(self) -> list[str]:
        return [s for s in EVAL_SPLITS if s in self.indexes]

    def evaluate(self, method: Method, split: str, device: str) -> dict[str, float]:
        # validation (model selection, every eval_every steps) scores one draw; the tests, eval_draws
        draws = self.bench.eval_draws if split in TEST_SPLITS else 1
        return evaluate(method, self.bench, self.indexes[split], device, draws)

    @property
    def record_config(self) -> dict[str, Any]:
        """What the record's config says of the evaluation protocol."""
        return {"eval_draws": self.bench.eval_draws}

    def extras(self, method: Method, device: str) -> dict[str, Any]:
        tests = {s: self.indexes[s] for s in TEST_SPLITS if s in self.indexes}
        curve = context_curve(method, self.bench, tests, device)
        return {
            "curves": {"context_size": curve} if curve is not None else {},
            "clustering": cluster_tasks(method, self.bench, tests, device),
        }

    def metric_info(self) -> dict[str, dict[str, Any]]:
        return {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": m} for m in self.bench.metrics}

    @staticmethod
    def extra_metric_info(extras: dict[str, Any]) -> dict[str, dict[str, Any]]:
        return cluster_metric_info() if extras.get("clustering") is not None else {}
