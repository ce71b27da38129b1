"""Image-regression episodes: seeded batches of tasks (a task is one object) with K context and T
target samples, as `baselines.api.Batch`.

A training batch is a pure function of (seed, step) (`benchmarks.sampling`), with the augmentation
hooks (`benchmarks.regression.hooks`) applied to it in numpy; evaluation episodes are fixed per
(split, task, draw).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import torch

from baselines.api import Batch
from benchmarks.sampling import CURVE_STREAM, DRAW_STREAM, eval_rng, step_rng
from benchmarks.task_index import TaskIndex


@dataclass
class Episode:
    """A batch in numpy before it becomes tensors; hooks edit it in place."""

    context_x: np.ndarray  # (B, K, C, H, W) float32
    context_y: np.ndarray  # (B, K, D) float32
    target_x: np.ndarray
    target_y: np.ndarray
    rows: np.ndarray | None = None  # (B, K + T) row numbers in the split, where known

    def to_batch(self) -> Batch:
        return Batch(
            *(
                torch.from_numpy(np.ascontiguousarray(a))
                for a in (self.context_x, self.context_y, self.target_x, self.target_y)
            )
        )


Hook = Callable[[Episode, np.random.Generator, int], None]


def load_episode(index: TaskIndex, rows: np.ndarray, k: int) -> Episode:
    """Decode the (B, K+T) rows of ``index``; context and target arrays are each contiguous."""
    context, target = rows[:, :k], rows[:, k:]
    return Episode(index.inputs_of(context), index.labels[context], index.inputs_of(target),
                   index.labels[target], rows)


def draw_episode(index: TaskIndex, tasks: Sequence[int], k: int, t: int, rng: np.random.Generator) -> Episode:
    return load_episode(index, index.pick(tasks, k, t, rng), k)


class TrainEpisodes(torch.utils.data.Dataset):
    """Map-style: item i is the batch of training step ``start + i``, a pure function of (seed, step)."""

    def __init__(
        self,
        index: TaskIndex,
        seed: int,
        steps: int,
        tasks_per_batch: int,
        context_range: tuple[int, int],
        targets: int,
        hooks: Sequence[Hook] = (),
        start: int = 0,
    ) -> None:
        if tasks_per_batch > len(index):
            tasks_per_batch = len(index)
        self.index, self.seed, self.start, self.stop = index, seed, start, steps
        self.tasks_per_batch, self.context_range, self.targets = tasks_per_batch, context_range, targets
        self.hooks = list(hooks)

    def __len__(self) -> int:
        return max(0, self.stop - self.start)

    def rows(self, step: int) -> tuple[np.ndarray, int, np.random.Generator]:
        """The (B, K+T) rows of training step ``step``, its K, and the rng for its hooks."""
        rng = step_rng(self.seed, step)
        tasks = rng.choice(len(self.index), self.tasks_per_batch, replace=False)
        k = self.index.max_context(int(rng.integers(self.context_range[0], self.context_range[1] + 1)))
        return self.index.pick(tasks, k, self.targets, rng), k, rng

    def __getitem__(self, i: int) -> Batch:
        step = self.start + i
        rows, k, rng = self.rows(step)
        episode = load_episode(self.index, rows, k)
        for hook in self.hooks:
            hook(episode, rng, step)
        return episode.to_batch()


def eval_rows(index: TaskIndex, k: int, targets: int,
              draws: int = 1) -> Iterator[tuple[int, int, np.ndarray]]:
    """(draw, task, its K+T rows: contexts then targets) of every fixed evaluation episode, in the
    order `eval_batches` scores them: every task of draw 0 first, each draw seeded by (task, draw).
    Reads no image, so a submission is checked against the same episodes (`benchmarks.submission`)."""
    k = index.max_context(k)
    for draw in range(draws):
        stream = (DRAW_STREAM, draw) if draw else ()
        for task in range(len(index)):
            yield draw, task, index.pick([task], k, targets, eval_rng(task, stream))[0]


def eval_batches(index: TaskIndex, k: int, targets: int, tasks_per_batch: int,
                 draws: int = 1) -> Iterator[Batch]:
    """The fixed evaluation episodes of a split (`eval_rows`), ``tasks_per_batch`` tasks a batch. A
    generator, so evaluating a large split holds one batch of decoded images at a time."""
    k = index.max_context(k)
    group: list[np.ndarray] = []
    for _, task, rows in eval_rows(index, k, targets, draws):
        group.append(rows)
        if len(group) == tasks_per_batch or task == len(index) - 1:
            yield load_episode(index, np.stack(group), k).to_batch()
            group = []


def curve_batches(index: TaskIndex, largest: int, targets: int, tasks_per_batch: int,
                  draws: int = 1) -> Iterator[Batch]:
    """The fixed episodes of the error against context size: every task ``draws`` times, each with
    ``largest`` contexts and ``targets`` targets drawn from its own stream (apart from `eval_batches`).
    A size K takes the first K contexts, so the contexts are nested and every K is scored on the same
    targets."""
    for draw in range(draws):
        stream = (CURVE_STREAM, draw) if draw else (CURVE_STREAM,)
        for first in range(0, len(index), tasks_per_batch):
            group = range(first, min(first + tasks_per_batch, len(index)))
            rows = np.concatenate([index.pick([task], largest, targets, eval_rng(task, stream))
                                   for task in group])
            yield load_episode(index, rows, largest).to_batch()


