"""The object-discovery kind (chapter 6): unsupervised training on the ``train`` images of a dsprites,
clevr or chairs set, scored on the held-out splits against their label maps (fg-ARI, ARI, PSNR,
SSIM and the mean slot count: `benchmarks.discovery.evaluate`).

A method of the kind takes a `baselines.api.DiscoveryBatch` and predicts a
`baselines.api.DiscoveryPrediction`; the dataset's K (``DiscoveryOptions.slots``) is its ``slots``
hyperparameter unless ``--hparam slots=`` says otherwise. ``--eval-dataset`` scores the test split of
another discovery set (clevr6 -> clevr10) and asks for that set's K at test time (an init whose
weights fix K keeps its own); validation, and so model selection, stays on the training set. A
test-only set (clevr10) cannot be trained on. The record's ``curves`` hold fg-ARI and PSNR on the
test splits against the test-time iterations (thesis Table 6.2: 1, 3 and 7).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import torch

from baselines.api import Method, TaskSpec
from benchmarks.discovery.episodes import TrainImages
from benchmarks.discovery.evaluate import evaluate
from benchmarks.discovery.images import SplitImages
from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.registry import BenchmarkDataset
from benchmarks.task import EVAL_SPLITS, TEST_SPLITS, Plan, no_study_flags, options_of, require_splits
from generators.dataset import Dataset
from generators.errors import UsageError

ITERATIONS = (1, 3, 7)  # test-time iterations of the curves (thesis Table 6.2)
CURVE_METRICS = ("fg_ari", "psnr")
LABELS = {"fg_ari": "fg-ARI", "ari": "ARI", "psnr": "PSNR", "ssim": "SSIM", "slots": "slots"}


@dataclass(frozen=True)
class DiscoveryOptions:
    """The discovery kind's entries of `BenchmarkDataset.options`."""

    slots: int  # K: the thesis' 5 for dsprites and chairs, 7 for clevr6 (objects + 1 for the background)
    batch_size: int = 16  # training images per step (thesis: 64)
    input_size: int | None = None  # the side images are resized to (None: as stored)
    test_only: bool = False  # no training images: only an --eval-dataset (clevr10)


class DiscoveryTask:
    # one thread: on the shared 2-core machine a slot-attention step ran 3-4x faster on one than on
    # two (benchmarks/PERF.md); --threads 2 on a quiet machine
    default_threads: ClassVar[int | None] = 1
    Options: ClassVar[type] = DiscoveryOptions

    @classmethod
    def plan(
        cls,
        bench: BenchmarkDataset,
        flags: dict[str, bool],
        steps: int,  # noqa: ARG003
        method_defaults: dict[str, Any],
        overrides: dict[str, Any],
        preset: str,  # noqa: ARG003
        eval_bench: BenchmarkDataset | None,  # noqa: ARG003
    ) -> Plan:
        options = options_of(DiscoveryTask, bench)
        if options.test_only:
            raise UsageError(
                f"{bench.name} is a test-only set: train on another discovery set and pass "
                f"--eval-dataset {bench.name}"
            )
        plan = no_study_flags(bench, flags)
        if "slots" in method_defaults and "slots" not in overrides:
            return Plan(plan.flags, {"slots": options.slots}, plan.config)
        return plan

    def __init__(
        self,
        bench: BenchmarkDataset,
        dataset: Dataset,
        plan: Plan,  # noqa: ARG002
        eval_bench: BenchmarkDataset | None = None,
        eval_dataset: Dataset | None = None,
    ) -> None:
        require_splits(dataset, "train", "val_ic")
        self.bench, options = bench, options_of(DiscoveryTask, bench)
        self.data = {s: SplitImages.load(dataset, s, options.input_size) for s in ("train", "val_ic")}
        size = self.data["train"].images.shape[-1]  # a test set of another size is resized to it
        tests = eval_dataset or dataset
        for s in TEST_SPLITS:
            if s in tests.splits:
                self.data[s] = SplitImages.load(tests, s, size)
        # another set's K at test time (clevr10: 11); None keeps the method's own
        self.test_slots = options_of(DiscoveryTask, eval_bench).slots if eval_bench is not None else None
        self.batch_size = options.batch_size
        self.spec = TaskSpec(tuple(self.data["train"].images.shape[1:]), 0, "vector")
        self.predictions: dict[str, np.ndarray] = {}  # split -> its last evaluation's (N, H, W) label maps

    def train_episodes(self, seed: int, steps: int, start: int) -> torch.utils.data.Dataset:
        return TrainImages(self.data["train"], seed, steps, start, self.batch_size)

    @property
    def eval_splits(self) -> list[str]:
        return [s for s in EVAL_SPLITS if s in self.data]

    def _slots(self, split: str) -> int | None:
        return self.test_slots if split in TEST_SPLITS else None

    def evaluate(self, method: Method, split: str, device: str) -> dict[str, float]:
        scores, self.predictions[split] = evaluate(
            method, self.data[split], device, self.bench.metrics, self._slots(split)
        )
        return scores

    @property
    def record_config(self) -> dict[str, Any]:
        return {"test_slots": self.test_slots} if self.test_slots is not None else {}

    def metric_info(self) -> dict[str, dict[str, Any]]:
        return {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": LABELS[m]} for m in self.bench.metrics}

    def analyses(self, method: Method, device: str) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        """fg-ARI and PSNR of the test splits against the test-time iterations."""
        tests = [s for s in TEST_SPLITS if s in self.data]
        if not tests or "iterations" not in method.hparams:
            return {}, {}
        values = {
            s: [
                evaluate(method, self.data[s], device, CURVE_METRICS, self._slots(s), n)[0]
                for n in ITERATIONS
            ]
            for s in tests
        }
        curves = {
            f"iterations_{m}": {
                "metric": m,
                "x": list(ITERATIONS),
                "splits": {s: [v[m] for v in values[s]] for s in tests},
            }
            for m in CURVE_METRICS
        }
        return {"curves": curves}, {}
