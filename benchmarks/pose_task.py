"""What the runner needs from a 6D-pose benchmark (MCMS): its indexes, the method's input spec,
training episodes, and evaluation on a split (overall and per category).

``eval_dataset`` (``mvbench run --eval-dataset``) evaluates the test splits of another benchmark
dataset (e.g. train on mcms-pbr, test on mcms-occlusion: the thesis' Table 4.6); validation, and so
model selection, stays on the training dataset.
"""

from __future__ import annotations

from typing import Any

import torch

from baselines.api import Method, TaskSpec
from benchmarks.pose_episodes import PoseIndex, PoseTrainEpisodes
from benchmarks.pose_eval import HIGHER, LABELS, evaluate_pose
from benchmarks.registry import BenchmarkDataset
from generators.dataset import Dataset
from generators.errors import UsageError

TEST_SPLITS = ("test_ic", "test_cc")


class PoseTask:
    def __init__(
        self, bench: BenchmarkDataset, dataset: Dataset, eval_dataset: Dataset | None = None
    ) -> None:
        if "train" not in dataset.splits or "val_ic" not in dataset.splits:
            raise UsageError(f"{dataset.card.name} needs train and val_ic splits")
        self.bench = bench
        size = bench.input_size
        self.indexes = {s: PoseIndex(dataset, s, bench.points, size=size) for s in ("train", "val_ic")}
        tests = eval_dataset or dataset
        size = self.indexes["train"].size  # a test dataset of another resolution is resized to it
        for s in TEST_SPLITS:
            if s in tests.splits:
                self.indexes[s] = PoseIndex(tests, s, bench.points, size=size)
        w, h = size
        self.spec = TaskSpec((3, h, w), 12, "vector")
        self.per_category: dict[str, dict[str, dict[str, float]]] = {}

    def train_episodes(self, seed: int, steps: int, start: int) -> torch.utils.data.Dataset:
        b = self.bench
        return PoseTrainEpisodes(
            self.indexes["train"],
            seed,
            steps,
            b.tasks_per_batch,
            b.context_range,
            b.images_per_task,
            start=start,
        )

    @property
    def eval_splits(self) -> list[str]:
        return [s for s in ("val_ic", *TEST_SPLITS) if s in self.indexes]

    def evaluate(self, method: Method, split: str, device: str) -> dict[str, float]:
        overall, by_category = evaluate_pose(
            method, self.indexes[split], self.bench.eval_context, self.bench.tasks_per_batch, device
        )
        self.per_category[split] = by_category
        return overall

    def extras(self, method: Method, device: str) -> dict[str, Any]:  # noqa: ARG002
        """Record fields beyond the metrics: the per-category table of the last evaluations."""
        return {"per_category": {s: v for s, v in self.per_category.items() if s in TEST_SPLITS}}

    @property
    def record_config(self) -> dict[str, Any]:
        """What the record's config says of the evaluation protocol: nothing beyond the registry's."""
        return {}

    def metric_info(self) -> dict[str, dict[str, Any]]:
        return {m: {"higher_is_better": HIGHER[m], "label": LABELS[m]} for m in self.bench.metrics}

    @staticmethod
    def extra_metric_info(extras: dict[str, Any]) -> dict[str, dict[str, Any]]:  # noqa: ARG004
        return {}
