"""A complete task kind: plain supervised regression (no context set), image -> label.

Each training batch is ``batch_size`` samples of the train split drawn by (seed, step); evaluation
scores every sample of a split once. A method sees a `baselines.api.Batch` with K = 0 contexts.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import torch

from baselines.api import Batch, Method, TaskSpec
from benchmarks.metrics import HIGHER_IS_BETTER, METRICS
from benchmarks.registry import BenchmarkDataset
from benchmarks.sampling import step_rng
from benchmarks.task import EVAL_SPLITS, NoOptions, Plan, no_study_flags, require_splits
from benchmarks.task_index import TaskIndex
from generators.dataset import Dataset


def _batch(index: TaskIndex, rows: np.ndarray) -> Batch:
    x = torch.from_numpy(index.inputs_of(rows[None]))  # (1, N, C, H, W): one "task" of N targets
    y = torch.from_numpy(index.labels[rows][None])
    return Batch(x[:, :0], y[:, :0], x, y)


class SupervisedSteps(torch.utils.data.Dataset):
    """Item i: the batch of training step ``start + i``, a function of (seed, step)."""

    def __init__(self, index: TaskIndex, seed: int, steps: int, start: int, batch_size: int) -> None:
        self.index, self.seed, self.start, self.stop, self.batch_size = index, seed, start, steps, batch_size

    def __len__(self) -> int:
        return max(0, self.stop - self.start)

    def __getitem__(self, i: int) -> Batch:
        rng = step_rng(self.seed, self.start + i)
        return _batch(self.index, rng.choice(len(self.index.labels), self.batch_size))


class SupervisedTask:
    default_threads: ClassVar[int | None] = None
    Options: ClassVar[type] = NoOptions

    @classmethod
    def plan(cls, bench: BenchmarkDataset, flags: dict[str, bool], steps: int,
             method_defaults: dict[str, Any], overrides: dict[str, Any], preset: str,
             eval_bench: BenchmarkDataset | None) -> Plan:
        return no_study_flags(bench, flags)

    def __init__(self, bench: BenchmarkDataset, dataset: Dataset, plan: Plan,
                 eval_bench: BenchmarkDataset | None = None, eval_dataset: Dataset | None = None) -> None:
        require_splits(dataset, "train", "val_ic")
        self.bench, tests = bench, eval_dataset or dataset
        self.indexes = {}
        for split in ("train", *EVAL_SPLITS):  # the test splits from --eval-dataset where given
            source = dataset if split in ("train", "val_ic") else tests
            if split in source.splits:
                self.indexes[split] = TaskIndex(source, split, bench.inputs, bench.label, bench.task_key)
        train = self.indexes["train"]
        self.spec = TaskSpec(train.inputs_of(np.array([0]))[0].shape, train.labels.shape[1], bench.label_kind)

    def train_episodes(self, seed: int, steps: int, start: int) -> torch.utils.data.Dataset:
        return SupervisedSteps(self.indexes["train"], seed, steps, start, self.bench.targets)

    @property
    def eval_splits(self) -> list[str]:
        return [s for s in EVAL_SPLITS if s in self.indexes]

    @property
    def record_config(self) -> dict[str, Any]:
        return {}

    def evaluate(self, method: Method, split: str, device: str) -> dict[str, float]:
        index = self.indexes[split]
        with torch.no_grad():
            batch = _batch(index, np.arange(len(index.labels))).to(device)
            pred = method.predict(batch)[0].cpu().numpy()
        return {m: float(np.mean(METRICS.get(m)(pred, index.labels))) for m in self.bench.metrics}

    def metric_info(self) -> dict[str, dict[str, Any]]:
        return {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": m} for m in self.bench.metrics}

    def analyses(self, method: Method, device: str) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        return {}, {}
