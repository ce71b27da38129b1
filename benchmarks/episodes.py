"""Episodes: seeded batches of tasks (a task is one object) with context and target sets.

`TaskIndex` holds one split's needed columns in memory undecoded (PNG bytes, labels), grouped by
task; images are decoded only for the rows an episode picks. A training batch is a pure function
of (seed, step), so a DataLoader with any number of workers, or a resumed run, sees the same
batches. Evaluation episodes are fixed per (split, task) and never depend on training.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import cv2
import numpy as np
import torch

from baselines.api import Batch
from generators.dataset import Dataset
from generators.errors import UsageError
from generators.features import Image

EVAL_SEED = 2**31 - 1  # the evaluation episodes' own stream, apart from every training seed
_POOLS: dict[int, ThreadPoolExecutor] = {}


def _decode_pool() -> ThreadPoolExecutor:
    """One decoding pool per process: a DataLoader worker forked from us has no pool threads."""
    pid = os.getpid()
    if pid not in _POOLS:
        _POOLS[pid] = ThreadPoolExecutor(max(1, min(4, os.cpu_count() or 1)), thread_name_prefix="decode")
    return _POOLS[pid]


def _imdecode(data: bytes) -> np.ndarray:
    """PNG bytes -> (C, H, W) RGB(A) or grey, contiguous, in the PNG's bit depth."""
    pixels = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    if pixels is None:
        raise ValueError("not a PNG image")
    if pixels.ndim == 2:
        return pixels[None]
    order = [2, 1, 0, 3][: pixels.shape[2]]  # OpenCV decodes BGR(A)
    return np.ascontiguousarray(pixels[..., order].transpose(2, 0, 1))


@dataclass
class Episode:
    """A batch in numpy before it becomes tensors; hooks edit it in place."""

    context_x: np.ndarray  # (B, K, C, H, W) float32
    context_y: np.ndarray  # (B, K, D) float32
    target_x: np.ndarray
    target_y: np.ndarray

    def to_batch(self) -> Batch:
        return Batch(
            *(
                torch.from_numpy(np.ascontiguousarray(a))
                for a in (self.context_x, self.context_y, self.target_x, self.target_y)
            )
        )


Hook = Callable[[Episode, np.random.Generator, int], None]


class TaskIndex:
    """One split, grouped into tasks, with the input and label columns held undecoded."""

    def __init__(
        self,
        dataset: Dataset,
        split: str,
        inputs: Sequence[str],
        label: str,
        task_key: Sequence[str] = ("category", "object"),
        cache_bytes: int = 2 * 2**30,
    ) -> None:
        for name in inputs:
            if not isinstance(dataset.features.get(name), Image):
                raise UsageError(f"{name!r} is not an image column of {dataset.card.name}")
        table = dataset.read_table(split, [*inputs, label, *task_key])
        self.inputs = list(inputs)
        self.cache_bytes = cache_bytes
        self._cache: dict[str, dict[int, np.ndarray]] = {n: {} for n in inputs}
        self._cached_bytes = 0
        self._media = {n: table.column(n).combine_chunks().field("bytes") for n in inputs}
        labels = np.asarray(table.column(label).to_pylist(), dtype=np.float32)
        self.labels = labels.reshape(len(labels), -1)
        keys = list(zip(*(table.column(k).to_pylist() for k in task_key), strict=True))
        groups: dict[tuple, list[int]] = {}
        for row, key in enumerate(keys):
            groups.setdefault(key, []).append(row)
        self.task_keys = sorted(groups)
        self.tasks = [np.asarray(groups[k]) for k in self.task_keys]
        self.smallest_task = min(len(rows) for rows in self.tasks)

    def max_context(self, k: int) -> int:
        """``k`` clamped so that every task keeps one target (tiny presets have few views)."""
        return max(1, min(k, self.smallest_task - 1))

    def __len__(self) -> int:
        return len(self.tasks)

    def _decoded(self, name: str, rows: np.ndarray) -> list[np.ndarray]:
        """(C, H, W) RGB(A) uint8/uint16 arrays of ``rows``, from the cache or decoded now."""
        cache = self._cache[name]
        missing = [r for r in dict.fromkeys(rows.tolist()) if r not in cache]
        fresh: dict[int, np.ndarray] = {}
        if missing:
            column = self._media[name]
            fresh = dict(
                zip(missing, _decode_pool().map(_imdecode, (column[r].as_py() for r in missing)), strict=True)
            )
            for row, pixels in fresh.items():
                if self._cached_bytes + pixels.nbytes <= self.cache_bytes:
                    cache[row] = pixels
                    self._cached_bytes += pixels.nbytes
        return [cache[r] if r in cache else fresh[r] for r in rows.tolist()]

    def images(self, rows: np.ndarray) -> np.ndarray:
        """(*rows.shape, C, H, W) float32 in [0, 1], the input columns stacked on the channel axis.

        The hot path of training. Decoded images are kept (as compact uint8 CHW) up to
        ``cache_bytes`` per process, because training draws every image many times; PNGs are
        decoded by OpenCV on a thread pool (imdecode releases the GIL)."""
        flat = rows.ravel()
        planes = []
        for name in self.inputs:
            pixels = np.stack(self._decoded(name, flat))
            scale = np.float32(1.0 / (65535.0 if pixels.dtype == np.uint16 else 255.0))
            planes.append(pixels.astype(np.float32) * scale)
        out = planes[0] if len(planes) == 1 else np.concatenate(planes, axis=1)
        return out.reshape(*rows.shape, *out.shape[1:])

    def pick(self, tasks: Sequence[int], k: int, t: int, rng: np.random.Generator) -> np.ndarray:
        """(B, K+T) row numbers: K context then T target rows of each task, drawn without
        replacement (targets repeat only when a task has fewer than K+T samples)."""
        picks = []
        for task in tasks:
            rows = self.tasks[task]
            if len(rows) < k + 1:
                raise UsageError(f"task {self.task_keys[task]} has {len(rows)} samples; K={k} needs {k + 1}")
            chosen = rng.permutation(rows)
            targets = chosen[k : k + t]
            if len(targets) < t:
                targets = np.concatenate([targets, rng.choice(chosen[k:], t - len(targets))])
            picks.append(np.concatenate([chosen[:k], targets]))
        return np.stack(picks)

    def episode(self, tasks: Sequence[int], k: int, t: int, rng: np.random.Generator) -> Episode:
        return self.load(self.pick(tasks, k, t, rng), k)

    def load(self, rows: np.ndarray, k: int) -> Episode:
        """Decode the (B, K+T) rows; context and target arrays are each contiguous."""
        context, target = rows[:, :k], rows[:, k:]
        return Episode(self.images(context), self.labels[context], self.images(target), self.labels[target])


def step_rng(seed: int, step: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(step,)))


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
        episode = self.index.load(rows, k)
        for hook in self.hooks:
            hook(episode, rng, step)
        return episode.to_batch()


def train_loader(episodes: TrainEpisodes, workers: int = 0) -> torch.utils.data.DataLoader:
    # Its own generator: creating the iterator must not draw from the global torch RNG, which the
    # runner checkpoints (batches themselves depend only on (seed, step)).
    return torch.utils.data.DataLoader(
        episodes,
        batch_size=None,
        shuffle=False,
        num_workers=workers,
        generator=torch.Generator().manual_seed(0),
    )


def eval_batches(index: TaskIndex, k: int, targets: int, tasks_per_batch: int) -> Iterator[Batch]:
    """The fixed evaluation episodes of a split: every task once, its draw seeded by its number.
    A generator, so evaluating a large split holds one batch of decoded images at a time."""
    k = index.max_context(k)
    for first in range(0, len(index), tasks_per_batch):
        group = range(first, min(first + tasks_per_batch, len(index)))
        parts = [index.episode([task], k, targets, step_rng(EVAL_SEED, task)) for task in group]
        yield Episode(
            *(
                np.concatenate([getattr(p, f) for p in parts])
                for f in ("context_x", "context_y", "target_x", "target_y")
            )
        ).to_batch()


@dataclass(frozen=True)
class TaskAugmentation:
    """Task augmentation: one label offset per task, drawn from a discrete set, added to its context
    and target labels alike (Rajendran et al. 2020); angles wrap at ``period``."""

    offsets: tuple[tuple[float, ...], ...]  # the candidate offsets (each of the label's dimension)
    period: float | None = None

    def __call__(self, episode: Episode, rng: np.random.Generator, step: int) -> None:
        choice = rng.integers(0, len(self.offsets), size=episode.context_y.shape[0])
        offset = np.asarray(self.offsets, dtype=np.float32)[choice][:, None, :]
        for name in ("context_y", "target_y"):
            value = getattr(episode, name) + offset
            setattr(episode, name, np.remainder(value, self.period) if self.period else value)


@dataclass(frozen=True)
class DomainRandomization:
    """Domain randomisation: composite each sample's stored object layer (an RGBA input column,
    e.g. shapenet2d's ``object_rgba``) onto a fresh real background, redrawn every ``every``
    training steps (the thesis re-composites every N iterations). Turns (.., 4, H, W) inputs into
    (.., 3, H, W); backgrounds depend on (seed, step // every, sample) only."""

    every: int = 1
    seed: int = 0
    folder: str | None = None  # a user photo folder (e.g. SUN2012); default: scikit-image's photos

    def __call__(self, episode: Episode, rng: np.random.Generator, step: int) -> None:
        from assets.procedural.backgrounds import real_background

        period = step // max(1, self.every)
        for name in ("context_x", "target_x"):
            layers = getattr(episode, name)
            if layers.shape[-3] != 4:
                raise UsageError("domain randomisation needs an RGBA object-layer input column")
            flat = layers.reshape(-1, *layers.shape[-3:])
            out = np.empty((len(flat), 3, *flat.shape[-2:]), np.float32)
            for i, layer in enumerate(flat):
                stream = np.random.default_rng(np.random.SeedSequence(
                    self.seed, spawn_key=(period, 0 if name == "context_x" else 1, i)))
                background = real_background(stream, layer.shape[-2:], self.folder)
                bg = background.transpose(2, 0, 1).astype(np.float32) / 255.0
                alpha = layer[3:4]
                out[i] = layer[:3] * alpha + bg * (1.0 - alpha)
            setattr(episode, name, out.reshape(*layers.shape[:-3], 3, *layers.shape[-2:]))
