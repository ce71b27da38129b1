"""The 6D-pose kind (chapter 4, MCMS): a task is one queried object, a sample one RGB-D image of
it as seed points with keypoint offsets (`benchmarks.pose.episodes`); scored by ADD, ADD-S, ADD(-S),
their 0.1d accuracies and the keypoint-offset L1 error, over each split and per category.

``mvbench run --eval-dataset`` evaluates the test splits of another benchmark dataset (e.g. train on
mcms-pbr, test on mcms-occlusion: the thesis' Table 4.6); validation, and so model selection, stays
on the training dataset.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch

from baselines.api import Method, TaskSpec
from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.pose.episodes import PoseIndex, PoseTrainEpisodes
from benchmarks.pose.evaluate import LABELS, evaluate_pose
from benchmarks.registry import BenchmarkDataset
from benchmarks.task import EVAL_SPLITS, TEST_SPLITS, Plan, no_study_flags, options_of, require_splits
from generators.dataset import Dataset


@dataclass(frozen=True)
class PoseOptions:
    """The pose kind's entries of `BenchmarkDataset.options`."""

    points: int = 256  # seed points sampled per image
    input_size: tuple[int, int] | None = None  # (W, H) the RGB input is resized to (None: as stored)
    images_per_task: int = 12  # images drawn per object in a training batch (thesis: 12)


class PoseTask:
    # one thread: the pose networks' ops are small, and two threads were slower (benchmarks/PERF.md)
    default_threads: ClassVar[int | None] = 1
    Options: ClassVar[type] = PoseOptions

    @classmethod
    def plan(cls, bench: BenchmarkDataset, flags: dict[str, bool], steps: int,  # noqa: ARG003
             method_defaults: dict[str, Any], overrides: dict[str, Any],  # noqa: ARG003
             preset: str, eval_bench: BenchmarkDataset | None) -> Plan:  # noqa: ARG003
        return no_study_flags(bench, flags)

    def __init__(self, bench: BenchmarkDataset, dataset: Dataset, plan: Plan,  # noqa: ARG002
                 eval_bench: BenchmarkDataset | None = None, eval_dataset: Dataset | None = None) -> None:
        require_splits(dataset, "train", "val_ic")
        self.bench, options = bench, options_of(PoseTask, bench)
        self.images_per_task = options.images_per_task
        self.indexes = {s: PoseIndex(dataset, s, options.points, size=options.input_size)
                        for s in ("train", "val_ic")}
        tests = eval_dataset or dataset
        size = self.indexes["train"].size  # a test dataset of another resolution is resized to it
        for s in TEST_SPLITS:
            if s in tests.splits:
                self.indexes[s] = PoseIndex(tests, s, options.points, size=size)
        w, h = size
        self.spec = TaskSpec((3, h, w), 12, "vector")
        self.per_category: dict[str, dict[str, dict[str, float]]] = {}
        self.predictions: dict[str, dict[int, tuple[np.ndarray, np.ndarray]]] = {}  # split -> task -> (R, t)

    def train_episodes(self, seed: int, steps: int, start: int) -> torch.utils.data.Dataset:
        b = self.bench
        return PoseTrainEpisodes(self.indexes["train"], seed, steps, b.tasks_per_batch, b.context_range,
                                 self.images_per_task, start=start)

    @property
    def eval_splits(self) -> list[str]:
        return [s for s in EVAL_SPLITS if s in self.indexes]

    def evaluate(self, method: Method, split: str, device: str) -> dict[str, float]:
        self.predictions[split] = {}  # `mvbench run --save-predictions` writes the test splits'
        overall, by_category = evaluate_pose(
            method, self.indexes[split], self.bench.eval_context, self.bench.tasks_per_batch, device,
            self.predictions[split],
        )
        self.per_category[split] = by_category
        return overall

    @property
    def record_config(self) -> dict[str, Any]:
        return {}  # nothing beyond the registry's

    def metric_info(self) -> dict[str, dict[str, Any]]:
        return {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": LABELS[m]} for m in self.bench.metrics}

    def analyses(self, method: Method, device: str) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:  # noqa: ARG002
        """The per-category table of the test splits' evaluations."""
        return {"per_category": {s: v for s, v in self.per_category.items() if s in TEST_SPLITS}}, {}
