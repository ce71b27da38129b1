"""The few-shot 6D-pose kind (chapter 5): training batches are MCMS training images with their
instance maps (the base segmentor's metric loss; `segmentor_cache` keeps the trained segmentor by its
fingerprint, and a run that finds it trains nothing); evaluation gives each test object's fixed
episode (M references, its queries: `protocol`) to the method and scores its poses (`evaluate`).

The protocol's settings are the method's hyperparameters ``references`` (0: the dataset's
``default_references``, 20, or as many as every test object has where that is fewer: the record's
``references`` says which) and ``selection``
(``random`` or ``fps``); asking for more references than a test object has is a usage error: before
any data is made where the dataset's options know the preset's limit (``max_references``), else
once the data is open, before any training. A ``val_ic`` object (checkpoint selection only, with
fewer images than the test objects where MCMS' ``--test-images-per-object`` is set) gets as many as
it has, up to the setting. ``val_ic`` scores its first ``val_objects`` objects at
each validation (a pose evaluation adapts a segmentor per object); with a cached segmentor nothing
changes between validations, so the first one's scores stand for the rest.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Any, ClassVar

import torch

from baselines.api import Method, TaskSpec
from baselines.sa6d.batches import SegmentationBatch
from benchmarks.fewshot import segmentor_cache
from benchmarks.fewshot.evaluate import LABELS, score_queries, summarise_tasks
from benchmarks.fewshot.index import Draw, FewShotIndex
from benchmarks.fewshot.protocol import DEFAULT_REFERENCES
from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.registry import BenchmarkDataset
from benchmarks.sampling import step_rng
from benchmarks.task import EVAL_SPLITS, TEST_SPLITS, Plan, no_study_flags, options_of, require_splits
from generators.dataset import Dataset
from generators.errors import UsageError


@dataclass(frozen=True)
class FewShotOptions:
    """The few-shot kind's entries of `BenchmarkDataset.options`."""

    query_scenes: int = 1  # scenes of each test object whose images are its queries
    max_queries: int = 0  # queries per object at most (0: every image of its query scenes)
    default_references: int = DEFAULT_REFERENCES  # references=0 means this (or fewer: see above)
    val_objects: int = 4  # val_ic objects scored at each validation
    images_per_step: int = 4  # segmentor training images per step
    # preset -> the fewest images any test object of the pinned data has outside its query scenes, so
    # that too many references is refused before the data is made (the run checks it again on the data)
    max_references: dict[str, int] = field(default_factory=dict)


class SegmentorSteps(torch.utils.data.Dataset):
    """Item i: the training images of step ``start + i``, a function of (seed, step); with a cached
    segmentor, item 0 carries it and every item is empty."""

    def __init__(self, index: FewShotIndex, seed: int, steps: int, start: int, images: int,
                 cached: dict | None) -> None:
        self.index, self.seed, self.start, self.stop = index, seed, start, steps
        self.images, self.cached = images, cached
        self.rows = len(index.K)

    def __len__(self) -> int:
        return max(0, self.stop - self.start)

    def __getitem__(self, i: int) -> SegmentationBatch:
        if self.cached is not None:
            w, h = self.index.size
            return SegmentationBatch(torch.zeros(0, 3, h, w), torch.zeros(0, 3, h, w),
                                     torch.zeros(0, h, w, dtype=torch.int64),
                                     torch.zeros(0, h, w, dtype=torch.bool), self.cached if i == 0 else None)
        rng = step_rng(self.seed, self.start + i)
        return self.index.segmentation_batch(rng.choice(self.rows, self.images, replace=False))


class FewShotTask:
    default_threads: ClassVar[int | None] = 1
    Options: ClassVar[type] = FewShotOptions

    @classmethod
    def plan(cls, bench: BenchmarkDataset, flags: dict[str, bool], steps: int,
             method_defaults: dict[str, Any], overrides: dict[str, Any], preset: str,
             eval_bench: BenchmarkDataset | None) -> Plan:
        plan = no_study_flags(bench, flags)
        hp = {**method_defaults, **overrides}
        if "references" not in hp or "selection" not in hp:
            raise UsageError(f"{bench.name} is a few-shot pose dataset: its methods take the references "
                             "and selection hyperparameters")
        tests = eval_bench or bench
        fewest = options_of(FewShotTask, tests).max_references.get(preset)
        if fewest is not None and isinstance(hp["references"], int) and hp["references"] > fewest:
            raise UsageError(f"references={hp['references']}: a test object of {tests.name} at {preset} has "
                             f"only {fewest} images outside its query scenes; {tests.name} at this preset "
                             f"allows at most {fewest}")
        segmentor = {k: hp[k] for k in segmentor_cache.SEGMENTOR_HPARAMS if k in hp}
        config = {"references_requested": hp["references"], "selection": hp["selection"],
                  "true_masks": hp.get("masks") == "gt"}
        if len(segmentor) == len(segmentor_cache.SEGMENTOR_HPARAMS):
            config["segmentor"] = {**segmentor, "steps": steps}
        return Plan(plan.flags, {}, config)

    def __init__(self, bench: BenchmarkDataset, dataset: Dataset, plan: Plan,
                 eval_bench: BenchmarkDataset | None = None, eval_dataset: Dataset | None = None) -> None:
        require_splits(dataset, "train", "val_ic")
        self.bench, self.options = bench, options_of(FewShotTask, bench)
        self.dataset, self.plan = dataset, plan
        q = (self.options.query_scenes, self.options.max_queries)
        self.indexes = {s: FewShotIndex(dataset, s, *q) for s in ("train", "val_ic")}
        tests = eval_dataset or dataset
        for s in TEST_SPLITS:
            if s in tests.splits:
                self.indexes[s] = FewShotIndex(tests, s, *q)
        requested, selection = plan.config["references_requested"], plan.config["selection"]
        tested = [s for s in self.eval_splits if s in TEST_SPLITS] or self.eval_splits
        fewest = min(self.indexes[s].available(t) for s in tested for t in range(len(self.indexes[s])))
        self.references = requested or min(self.options.default_references, fewest)
        if self.references < 1:
            raise UsageError(f"{dataset.card.name}: a test object has no image outside its query scenes")
        for split in tested:
            index = self.indexes[split]
            for task in range(len(index)):
                if index.available(task) < self.references:
                    category, instance = index.task_keys[task]
                    raise UsageError(
                        f"references={self.references}: object {category}/{instance} of {split} has "
                        f"{index.available(task)} images outside its query scenes; {bench.name} at this "
                        f"preset allows at most {fewest}")
        # every draw now: too many references is a usage error before any training. val_ic (checkpoint
        # selection only) keeps 12 images per object where the test splits have more (MCMS'
        # --test-images-per-object), so each of its objects gets as many as it has, up to the setting
        self.tested, self.selection = tested, selection
        self.draws: dict[str, list[Draw]] = self._draw(0)  # redrawn by `train_episodes`' seed
        counts = ", ".join(f"{s} {len(self.indexes[s])}" for s in self.eval_splits)
        how = "the default" if not requested else "as asked"
        capped = sum(len(d.references) < self.references for s, ds in self.draws.items() for d in ds)
        _say(f"{bench.name}: test objects {counts}; {self.references} {selection} references each ({how}; "
             f"every test object has at least {fewest}"
             + (f"; {capped} val_ic objects have fewer and get all theirs" if capped else "")
             + f"); queries: its images in {q[0]} scene(s) of its own"
             + (f", at most {q[1]}" if q[1] else ""))
        w, h = self.indexes["train"].size
        self.spec = TaskSpec((3, h, w), 12, "vector")
        self.key: str | None = None
        self.cached = False
        self.segmentor_step: int | None = None  # the step the segmentor in use was selected at
        self.per_category: dict[str, dict[str, dict[str, float]]] = {}
        self._val_memo: dict[str, float] | None = None
        self.stored = False  # the trained segmentor is in the cache
        self.lock: segmentor_cache.TrainingLock | None = None  # held while this run trains it

    def _draw(self, seed: int) -> dict[str, list[Draw]]:
        """Every evaluation split's reference draws for the run's ``seed`` (the issue's protocol: the
        seeds are the reference draw and the segmentor's training)."""
        return {s: [self.indexes[s].draw(t, min(self.references, self.indexes[s].available(t))
                                         if s not in self.tested else self.references, self.selection, seed)
                    for t in range(len(self.indexes[s]))]
                for s in self.eval_splits}

    def train_episodes(self, seed: int, steps: int, start: int) -> torch.utils.data.Dataset:
        if seed:
            self.draws = self._draw(seed)
        cached = None
        if "segmentor" in self.plan.config:
            self.key = segmentor_cache.fingerprint(self.dataset.card.fingerprint, seed, steps,
                                                   self.options.images_per_step,
                                                   self.plan.config["segmentor"])
            cached = segmentor_cache.load(self.key)
            if cached is None and start < steps:
                self.lock = segmentor_cache.TrainingLock(self.key)
                self.lock.acquire(lambda: _say(f"base segmentor {self.key[:12]}: another run is training "
                                               "it; waiting to load it from the cache"))
                cached = segmentor_cache.load(self.key)  # the run that held the lock may have stored it
                if cached is not None:
                    self.lock.release()
            self.cached = cached is not None
            self.segmentor_step = segmentor_cache.selected_step(self.key) if self.cached else None
            _say(f"base segmentor {self.key[:12]}: " + (
                "cached, trained no further" if self.cached else
                f"training {steps - start} steps (to step {steps}), then cached at "
                f"{segmentor_cache.path(self.key)}"))
        return SegmentorSteps(self.indexes["train"], seed, steps, start, self.options.images_per_step, cached)

    @property
    def eval_splits(self) -> list[str]:
        return [s for s in EVAL_SPLITS if s in self.indexes]

    def evaluate(self, method: Method, split: str, device: str) -> dict[str, float]:  # noqa: ARG002
        if split == "val_ic" and self.cached and self._val_memo is not None:
            return self._val_memo
        if (split in TEST_SPLITS and self.key and not self.cached and not self.stored
                and hasattr(method, "segmentor_state")):
            # the runner has loaded the checkpoint selected on val_ic: that segmentor is the one to keep
            self.segmentor_step = getattr(method, "trained_steps", None)
            segmentor_cache.store(self.key, method.segmentor_state(), self.segmentor_step)
            self.stored = True
            if self.lock is not None:
                self.lock.release()
        index, draws = self.indexes[split], self.draws[split]
        tasks = range(min(self.options.val_objects, len(index))) if split == "val_ic" else range(len(index))
        scored = []
        for task in tasks:
            prediction = method.predict(index.episode(task, draws[task], self.plan.config["true_masks"]))
            scored.append((task, score_queries(index, task, draws[task].queries, prediction)))
        overall, by_category = summarise_tasks(index, scored)
        if split == "val_ic":
            self._val_memo = overall
        else:
            self.per_category[split] = by_category
        return overall

    @property
    def record_config(self) -> dict[str, Any]:
        return {"references": self.references, "query_scenes": self.options.query_scenes,
                "val_objects": self.options.val_objects, "images_per_step": self.options.images_per_step,
                **({"segmentor_fingerprint": self.key, "segmentor_cached": self.cached,
                    "segmentor_step": self.segmentor_step} if self.key else {})}

    def metric_info(self) -> dict[str, dict[str, Any]]:
        return {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": LABELS[m]} for m in self.bench.metrics}

    def analyses(self, method: Method, device: str) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:  # noqa: ARG002
        """The per-category tables of the test splits."""
        return {"per_category": {s: v for s, v in self.per_category.items() if s in TEST_SPLITS}}, {}



def _say(message: str) -> None:
    """What the run does, on stderr beside the runner's log (the protocol resolved, the cache)."""
    print(message, file=sys.stderr)
