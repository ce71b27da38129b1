"""The training-batch hooks of the chapter-3 study: task augmentation (label offsets, rotations) and
domain randomisation. A hook edits an `Episode` in place, given the step's rng and the step; which
hooks a run uses is `benchmarks.regression.augmentations`' business.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import torch

from baselines.augment import DataAugmentation
from benchmarks.regression.episodes import Episode
from generators.errors import UsageError

DA_STREAM = 1  # spawn key of DA's torch generator within a training step's stream


@dataclass(frozen=True)
class DataAugmentationHook:
    """`baselines.augment.DataAugmentation` on an episode's context and target images, with a torch
    generator seeded by (seed, step); pixel-position labels follow their images."""

    augment: DataAugmentation
    seed: int
    positions: bool = False

    def __call__(self, episode: Episode, rng: np.random.Generator, step: int) -> None:
        state = np.random.SeedSequence(self.seed, spawn_key=(step, DA_STREAM)).generate_state(2, np.uint32)
        generator = torch.Generator().manual_seed(int(state[0]) << 32 | int(state[1]))
        sets = [torch.from_numpy(np.ascontiguousarray(getattr(episode, n), np.float32))
                for n in ("context_x", "target_x")]
        shapes = [s.shape for s in sets]
        images, maps = self.augment(torch.cat([s.flatten(0, 1) for s in sets]), generator)
        split = shapes[0][0] * shapes[0][1]
        episode.context_x = images[:split].reshape(shapes[0]).numpy()
        episode.target_x = images[split:].reshape(shapes[1]).numpy()
        if self.positions:
            height, width = shapes[0][-2:]
            labels = torch.cat([torch.from_numpy(np.asarray(episode.context_y, np.float32)).flatten(0, 1),
                                torch.from_numpy(np.asarray(episode.target_y, np.float32)).flatten(0, 1)])
            moved = maps.apply(labels, width, height).numpy()
            episode.context_y = moved[:split].reshape(episode.context_y.shape)
            episode.target_y = moved[split:].reshape(episode.target_y.shape)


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
    (`benchmarks.regression.augmentations` reads the axes from the dataset card)."""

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
