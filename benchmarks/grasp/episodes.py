"""Grasp episodes: a task is one object, a sample one grasp trial of it (the 32x32 depth crop, the
grasp depth z and the binary outcome), as `baselines.api.GraspBatch`.

A training batch draws ``tasks_per_batch`` objects and, for all of them, one K from the context range
(0 to 15: the thesis' training range), then K context and T target trials of each object, a pure
function of (seed, step). Evaluation has one fixed draw per object (seeded by its task number): its
trials in a random order, the first ``largest`` (20, or fewer where an object has fewer trials) the
nested contexts and the rest the targets, so that every K = 0 ... largest is scored on the same
targets (the error-against-context curve).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np
import torch

from baselines.api import GraspBatch
from benchmarks.sampling import eval_rng, pick_rows, step_rng
from benchmarks.task_index import TaskIndex
from generators.dataset import Dataset

INPUT = "depth"  # the GQ-CNN crop (float map, metres)
DEPTH = "grasp_depth"
LABEL = "success"


class GraspIndex:
    """One split's trials grouped by object: crops (decoded on demand), grasp depths, outcomes."""

    def __init__(self, dataset: Dataset, split: str, task_key: Sequence[str]) -> None:
        self.dataset, self.split = dataset, split
        self.trials = TaskIndex(dataset, split, [INPUT], LABEL, task_key)
        table = dataset.read_table(split, [DEPTH])
        self.z = np.asarray(table.column(DEPTH).to_pylist(), np.float32)[:, None]
        self.crop_shape = self.trials.inputs_of(self.tasks[0][:1]).shape[1:]  # (1, H, W)

    def __len__(self) -> int:
        return len(self.trials)

    @property
    def tasks(self) -> list[np.ndarray]:
        return self.trials.tasks

    @property
    def task_keys(self) -> list[tuple]:
        return self.trials.task_keys

    @property
    def smallest_task(self) -> int:
        return self.trials.smallest_task

    def arrays(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(crops (*rows.shape, 1, H, W), z (*rows.shape, 1), outcomes (*rows.shape, 1))."""
        crops = (self.trials.inputs_of(rows) if rows.size
                 else np.zeros((*rows.shape, *self.crop_shape), np.float32))  # K = 0
        return crops, self.z[rows], self.trials.labels[rows]

    def batch(self, rows: np.ndarray, k: int) -> GraspBatch:
        """The (B, K + T) rows as a batch: the first ``k`` of each object its context."""
        cd, cz, cy = self.arrays(np.ascontiguousarray(rows[:, :k]))
        td, tz, ty = self.arrays(np.ascontiguousarray(rows[:, k:]))
        return GraspBatch(*(torch.from_numpy(np.ascontiguousarray(a)) for a in (cd, cz, cy, td, tz, ty)))


class GraspTrainEpisodes(torch.utils.data.Dataset):
    """Map-style: item i is the batch of training step ``start + i``, a pure function of (seed, step)."""

    def __init__(self, index: GraspIndex, seed: int, steps: int, tasks_per_batch: int,
                 context_range: tuple[int, int], targets: int, start: int = 0) -> None:
        self.index, self.seed, self.start, self.stop = index, seed, start, steps
        self.tasks_per_batch = min(tasks_per_batch, len(index))
        self.context_range, self.targets = context_range, targets

    def __len__(self) -> int:
        return max(0, self.stop - self.start)

    def __getitem__(self, i: int) -> GraspBatch:
        rng = step_rng(self.seed, self.start + i)
        tasks = rng.choice(len(self.index), self.tasks_per_batch, replace=False)
        k = min(int(rng.integers(self.context_range[0], self.context_range[1] + 1)),
                self.index.smallest_task - 1)  # every object keeps a target (tiny: 4 trials)
        rows = np.stack([pick_rows(self.index.tasks[t], k, self.targets, rng, self.index.task_keys[t])
                         for t in tasks])
        return self.index.batch(rows, k)


def largest_context(index: GraspIndex, max_context: int) -> int:
    """The largest evaluation K: ``max_context``, or fewer so that every object keeps a target."""
    return max(0, min(max_context, index.smallest_task - 1))


def eval_batches(index: GraspIndex, largest: int, tasks_per_batch: int) -> Iterator[GraspBatch]:
    """The fixed evaluation episodes of a split: per object its trials in a seeded random order, the
    first ``largest`` the (nested) contexts, the next ``smallest_task - largest`` the targets."""
    rows = eval_rows(index, largest)
    for first in range(0, len(index), tasks_per_batch):
        yield index.batch(rows[first:first + tasks_per_batch], largest)


def eval_rows(index: GraspIndex, largest: int) -> np.ndarray:
    """(objects, smallest_task) rows of the fixed evaluation draws, in task order: each object's trials
    in the order ``eval_rng(task)`` draws them, the first ``largest`` its nested contexts."""
    return np.stack([eval_rng(task).permutation(index.tasks[task])[:index.smallest_task]
                     for task in range(len(index))])
