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
from dataclasses import dataclass, field

import cv2
import numpy as np
import torch

from baselines.api import Batch
from generators.dataset import Dataset
from generators.errors import UsageError
from generators.features import Image

EVAL_SEED = 2**31 - 1  # the evaluation episodes' own stream, apart from every training seed
CURVE_STREAM = 1  # spawn key of the context-size curve's episodes within EVAL_SEED
DRAW_STREAM = 2  # spawn key of the second and later evaluation draws within EVAL_SEED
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
    rows: np.ndarray | None = None  # (B, K + T) row numbers in the split, where known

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
        return np.stack([pick_rows(self.tasks[task], k, t, rng, self.task_keys[task]) for task in tasks])

    def episode(self, tasks: Sequence[int], k: int, t: int, rng: np.random.Generator) -> Episode:
        return self.load(self.pick(tasks, k, t, rng), k)

    def load(self, rows: np.ndarray, k: int) -> Episode:
        """Decode the (B, K+T) rows; context and target arrays are each contiguous."""
        context, target = rows[:, :k], rows[:, k:]
        return Episode(self.images(context), self.labels[context], self.images(target), self.labels[target],
                       rows)


def pick_rows(rows: np.ndarray, k: int, t: int, rng: np.random.Generator, key) -> np.ndarray:
    """(K+T,) of one task's ``rows``: K context then T target rows, drawn without replacement
    (targets repeat only when the task has fewer than K+T samples); ``key`` names it in errors."""
    if len(rows) < k + 1:
        raise UsageError(f"task {key} has {len(rows)} samples; K={k} needs {k + 1}")
    chosen = rng.permutation(rows)
    targets = chosen[k : k + t]
    if len(targets) < t:
        targets = np.concatenate([targets, rng.choice(chosen[k:], t - len(targets))])
    return np.concatenate([chosen[:k], targets])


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


def eval_rng(task: int, stream: tuple[int, ...] = ()) -> np.random.Generator:
    """Task ``task``'s evaluation stream: ``()`` its first test draw (the one draw every record
    before several draws, 2026-12-18, was scored on), ``(DRAW_STREAM, d)`` its test draw d > 0,
    ``(CURVE_STREAM,)`` and ``(CURVE_STREAM, d)`` the context-size curve's draws."""
    return np.random.default_rng(np.random.SeedSequence(EVAL_SEED, spawn_key=(task, *stream)))


def eval_batches(index: TaskIndex, k: int, targets: int, tasks_per_batch: int,
                 draws: int = 1) -> Iterator[Batch]:
    """The fixed evaluation episodes of a split: every task ``draws`` times, each draw of contexts
    and targets seeded by (task, draw), all tasks of draw 0 first. A generator, so evaluating a
    large split holds one batch of decoded images at a time."""
    k = index.max_context(k)
    for draw in range(draws):
        for first in range(0, len(index), tasks_per_batch):
            group = range(first, min(first + tasks_per_batch, len(index)))
            stream = (DRAW_STREAM, draw) if draw else ()
            parts = [index.episode([task], k, targets, eval_rng(task, stream)) for task in group]
            yield Episode(
                *(
                    np.concatenate([getattr(p, f) for p in parts])
                    for f in ("context_x", "context_y", "target_x", "target_y")
                )
            ).to_batch()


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
            yield index.load(rows, largest).to_batch()


def quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (..., 4) quaternions (w, x, y, z), broadcast."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], -1)


def axis_angle_quaternion(axis: Sequence[float], angles: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions of rotations by ``angles`` (radians) about the unit ``axis``."""
    axis = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    half = np.asarray(angles, np.float64)[..., None] / 2
    return np.concatenate([np.cos(half), np.sin(half) * axis], -1)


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
class RotationTaskAugmentation:
    """Task augmentation of rotation labels (unit quaternions, w >= 0): per task, angles drawn from
    two discrete sets turn every label q of the task into q_pre(a) q q_post(b), rotations by a about
    ``pre_axis`` and by b about ``post_axis``. For ShapeNet2D, whose label is the camera-frame
    rotation from the canonical view, these are the elevation and azimuth noise of the thesis
    (`benchmarks.augmentations` derives the axes from the recipe's camera)."""

    pre_axis: tuple[float, float, float]
    pre_angles: tuple[float, ...]  # radians
    post_axis: tuple[float, float, float]
    post_angles: tuple[float, ...]

    def __call__(self, episode: Episode, rng: np.random.Generator, step: int) -> None:
        tasks = episode.context_y.shape[0]
        a = np.asarray(self.pre_angles)[rng.integers(0, len(self.pre_angles), tasks)]
        b = np.asarray(self.post_angles)[rng.integers(0, len(self.post_angles), tasks)]
        pre = axis_angle_quaternion(self.pre_axis, a)[:, None]
        post = axis_angle_quaternion(self.post_axis, b)[:, None]
        for name in ("context_y", "target_y"):
            q = quaternion_product(quaternion_product(pre, getattr(episode, name)), post)
            q = np.where(q[..., :1] < 0, -q, q) / np.linalg.norm(q, axis=-1, keepdims=True)
            setattr(episode, name, q.astype(np.float32))


@dataclass
class DomainRandomization:
    """Domain randomisation: composite each training sample's stored object layer (an RGBA input
    column, e.g. shapenet2d's ``object_rgba``) onto a real background, redrawn every ``every``
    training steps (the thesis regenerates the backgrounds of all training data every N
    iterations). Turns (.., 4, H, W) inputs into (.., 3, H, W).

    Each period ``step // every`` draws a bank of ``bank`` backgrounds and a random affine map of
    row numbers onto it, so a training image keeps one background for a whole period, whichever
    step draws it, and gets a new one at the next (the thesis' code, likewise, assigns images of a
    fixed background bank at random). Backgrounds depend on (seed, period, row) only; building a
    bank costs about 2 ms per background, once per period and process."""

    every: int = 1
    seed: int = 0
    folder: str | None = None  # a user photo folder (e.g. SUN2012); default: scikit-image's photos
    bank: int = 256  # a power of two: then any odd multiplier maps rows onto it evenly
    _cache: tuple | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.bank < 1 or self.bank & (self.bank - 1):
            raise ValueError(f"the background bank must be a power of two, got {self.bank}")

    def backgrounds(self, period: int, size: tuple[int, int]) -> tuple[np.ndarray, int, int]:
        """(bank, 3, H, W) float32 backgrounds of a period, and the map's multiplier and offset."""
        from assets.procedural.backgrounds import real_background

        if self._cache is None or self._cache[:2] != (period, size):
            streams = np.random.SeedSequence(self.seed, spawn_key=(period,)).spawn(self.bank + 1)
            images = np.stack([real_background(np.random.default_rng(s), size, self.folder)
                               for s in streams[1:]])
            pick = np.random.default_rng(streams[0])
            multiplier, offset = 2 * int(pick.integers(self.bank)) + 1, int(pick.integers(self.bank))
            bank = images.transpose(0, 3, 1, 2).astype(np.float32) / np.float32(255.0)
            self._cache = (period, size, bank, multiplier, offset)
        return self._cache[2:]

    def __call__(self, episode: Episode, rng: np.random.Generator, step: int) -> None:
        if episode.rows is None:
            raise ValueError("domain randomisation needs the episode's row numbers")
        period = step // max(1, self.every)
        k = episode.context_x.shape[1]
        for name, rows in (("context_x", episode.rows[:, :k]), ("target_x", episode.rows[:, k:])):
            layers = getattr(episode, name)
            if layers.shape[-3] != 4:
                raise UsageError("domain randomisation needs an RGBA object-layer input column")
            bank, multiplier, offset = self.backgrounds(period, tuple(layers.shape[-2:]))
            background = bank[(rows.astype(np.int64) * multiplier + offset) % self.bank]
            alpha = layers[..., 3:4, :, :]
            setattr(episode, name, layers[..., :3, :, :] * alpha + background * (1.0 - alpha))
