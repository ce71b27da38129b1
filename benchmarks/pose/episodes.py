"""Pose episodes: seeded batches of 6D-pose tasks from an MCMS split, as `baselines.api.PoseBatch`.

A task is one queried object (its images across scenes). For each image the index decodes RGB,
depth and the modal mask, samples ``points`` seed pixels with valid depth (uniformly, the
queried object's share of them being what it is: FFB6D samples the whole image too) and
back-projects them to camera-frame points; the labels are whether a point lies on the queried
object and its offsets to the object's 9 keypoints in the camera frame. The network input is the
RGB image resized to ``size`` (the pixel index of a point is in that grid). Point sampling is
seeded per (image, draw), so a training batch is a pure function of (seed, step) as in
`benchmarks.sampling`, and evaluation episodes are fixed per task.

Model points for ADD are the vertices of the object's mesh as the dataset stores it (at most
``MODEL_POINTS``, a fixed subsample), with its diameter and symmetry.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Sequence
from dataclasses import dataclass

import cv2
import numpy as np
import torch

from baselines.api import PoseBatch
from benchmarks.sampling import eval_rng, pick_rows, step_rng
from generators import media
from generators.dataset import Dataset
from generators.errors import UsageError

MODEL_POINTS = 1000
_COLUMNS = (
    "image",
    "depth",
    "mask",
    "K",
    "R",
    "t",
    "keypoints_3d",
    "category",
    "object",
    "meshes",
    "scales",
    "symmetries",
    "diameters",
)


@dataclass
class ImageSample:
    """One decoded image with its sampled points and labels (numpy)."""

    rgb: np.ndarray  # (3, H', W') float32
    points: np.ndarray  # (M, 3)
    pixels: np.ndarray  # (M,) int64 in the resized grid
    seg: np.ndarray  # (M,) float32
    offsets: np.ndarray  # (M, 9, 3)
    R: np.ndarray
    t: np.ndarray


@dataclass(frozen=True)
class ModelInfo:
    points: np.ndarray  # (P, 3) object frame, metres
    diameter: float
    symmetric: bool


def model_info(dataset: Dataset, reference: str, symmetry: str, diameter: float) -> ModelInfo:
    """An object's ADD model: its stored mesh's vertices (the dataset's own, at most ``MODEL_POINTS``
    of them, a fixed subsample), its diameter and whether its symmetry tag is other than "none"."""
    vertices = np.asarray(dataset.mesh(reference).vertices)
    if len(vertices) > MODEL_POINTS:
        pick = np.random.default_rng(0).choice(len(vertices), MODEL_POINTS, replace=False)
        vertices = vertices[np.sort(pick)]
    return ModelInfo(vertices, float(diameter), symmetry != "none")


class PoseIndex:
    """One MCMS split grouped into tasks (one per queried object), media held undecoded."""

    def __init__(
        self,
        dataset: Dataset,
        split: str,
        points: int = 512,
        size: tuple[int, int] | None = None,
        cache_bytes: int = 2 * 2**30,
    ) -> None:
        missing = [c for c in _COLUMNS if c not in dataset.features]
        if missing:
            raise UsageError(f"{dataset.card.name} is not a 6D-pose dataset (no column {missing[0]!r})")
        table = dataset.read_table(split, list(_COLUMNS))
        self.split, self.points = split, points
        self._image = table.column("image").combine_chunks().field("bytes")
        self._depth = table.column("depth").combine_chunks()
        self._mask = table.column("mask").combine_chunks().field("bytes")
        n = table.num_rows
        self.K = np.asarray(table.column("K").to_pylist(), np.float64).reshape(n, 3, 3)
        self.R = np.asarray([r[:9] for r in table.column("R").to_pylist()], np.float64).reshape(n, 3, 3)
        self.t = np.asarray([t[:3] for t in table.column("t").to_pylist()], np.float64).reshape(n, 3)
        self.kp = np.asarray([k[:27] for k in table.column("keypoints_3d").to_pylist()], np.float64).reshape(
            n, 9, 3
        )
        first = dataset.get(split, 0)
        h, w = first["image"].shape[:2]
        self.full_size = (w, h)
        self.size = size or (w, h)
        keys = list(
            zip(table.column("category").to_pylist(), table.column("object").to_pylist(), strict=True)
        )
        groups: dict[tuple, list[int]] = {}
        for row, key in enumerate(keys):
            groups.setdefault(key, []).append(row)
        self.task_keys = sorted(groups)
        self.tasks = [np.asarray(groups[k]) for k in self.task_keys]
        meshes = table.column("meshes").to_pylist()
        scales = table.column("scales").to_pylist()
        symmetries = table.column("symmetries").to_pylist()
        diameters = table.column("diameters").to_pylist()
        self._model_args = {
            key: (meshes[rows[0]][0], scales[rows[0]][0], symmetries[rows[0]][0], diameters[rows[0]][0])
            for key, rows in groups.items()
        }
        self._models: dict[tuple, ModelInfo] = {}
        self._dataset = dataset
        self.cache_bytes, self._cached_bytes = cache_bytes, 0
        self._cache: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def __len__(self) -> int:
        return len(self.tasks)

    def model(self, task: int) -> ModelInfo:
        key = self.task_keys[task]
        if key not in self._models:
            reference, _, symmetry, diameter = self._model_args[key]
            self._models[key] = model_info(self._dataset, reference, symmetry, diameter)
        return self._models[key]

    def decoded(self, row: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Row ``row``'s RGB (resized to ``size``, uint8), depth (metres) and label map, decoded once
        and kept while the cache has room (``cache_bytes``): decoding was about 40% of a training
        step (benchmarks/PERF.md), and a batch draws the same rows again and again."""
        hit = self._cache.get(row)
        if hit is not None:
            return hit
        rgb = media.decode_png(self._image[row].as_py())
        depth = media.decode_exr(self._depth[row].as_py(), ("Y",))
        mask = media.decode_png(self._mask[row].as_py())
        sw, sh = self.size
        if (sw, sh) != (rgb.shape[1], rgb.shape[0]):
            rgb = cv2.resize(rgb, (sw, sh), interpolation=cv2.INTER_AREA)
        arrays = (rgb, depth, mask)
        size = sum(a.nbytes for a in arrays)
        if self._cached_bytes + size <= self.cache_bytes:
            self._cache[row] = arrays
            self._cached_bytes += size
        return arrays

    def sample(self, row: int, rng: np.random.Generator) -> ImageSample:
        rgb, depth, mask = self.decoded(row)
        valid = np.flatnonzero(depth.reshape(-1) > 0)
        if len(valid) == 0:
            raise ValueError(f"{self.split} row {row} has no valid depth")
        chosen = rng.choice(valid, self.points, replace=len(valid) < self.points)
        h, w = depth.shape
        v, u = np.divmod(chosen, w)
        z = depth.reshape(-1)[chosen].astype(np.float64)
        K = self.K[row]
        points = np.stack([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z], axis=1)
        keypoints = self.kp[row] @ self.R[row].T + self.t[row]
        offsets = keypoints[None, :, :] - points[:, None, :]
        sw, sh = self.size
        pixels = (np.minimum(v * sh // h, sh - 1) * sw + np.minimum(u * sw // w, sw - 1)).astype(np.int64)
        return ImageSample(
            np.ascontiguousarray(rgb.transpose(2, 0, 1), np.float32) / 255.0,
            points.astype(np.float32),
            pixels,
            (mask.reshape(-1)[chosen] == 1).astype(np.float32),
            offsets.astype(np.float32),
            self.R[row],
            self.t[row],
        )

    def batch(
        self, tasks: Sequence[int], k: int, t: int, rng: np.random.Generator
    ) -> tuple[PoseBatch, np.ndarray]:
        """A PoseBatch of ``tasks`` with K context and T target images each, and the (B, K+T) rows."""
        picks = np.stack([pick_rows(self.tasks[task], k, t, rng, self.task_keys[task]) for task in tasks])
        samples = [[self.sample(int(r), rng) for r in rows] for rows in picks]

        def stack(name: str, part: slice) -> torch.Tensor:
            return torch.from_numpy(
                np.stack([np.stack([getattr(s, name) for s in task[part]]) for task in samples])
            )

        c, g = slice(0, k), slice(k, None)
        batch = PoseBatch(
            context_rgb=stack("rgb", c),
            context_points=stack("points", c),
            context_pixels=stack("pixels", c),
            context_seg=stack("seg", c),
            context_offsets=stack("offsets", c),
            target_rgb=stack("rgb", g),
            target_points=stack("points", g),
            target_pixels=stack("pixels", g),
            target_seg=stack("seg", g),
            target_offsets=stack("offsets", g),
            keypoints=torch.from_numpy(np.stack([self.kp[rows[0]] for rows in picks]).astype(np.float32)),
            target_R=stack("R", g).float(),
            target_t=stack("t", g).float(),
        )
        return batch, picks

    def max_context(self, k: int) -> int:
        return max(1, min(k, min(len(rows) for rows in self.tasks) - 1))


class PoseTrainEpisodes(torch.utils.data.Dataset):
    """Item i is the batch of training step ``start + i``: a pure function of (seed, step)."""

    def __init__(
        self,
        index: PoseIndex,
        seed: int,
        steps: int,
        tasks_per_batch: int,
        context_range: tuple[int, int],
        images_per_task: int,
        start: int = 0,
    ) -> None:
        self.index, self.seed, self.start, self.stop = index, seed, start, steps
        self.tasks_per_batch = min(tasks_per_batch, len(index))
        self.context_range, self.images_per_task = context_range, images_per_task

    def __len__(self) -> int:
        return max(0, self.stop - self.start)

    def __getitem__(self, i: int) -> PoseBatch:
        rng = step_rng(self.seed, self.start + i)
        tasks = rng.choice(len(self.index), self.tasks_per_batch, replace=False)
        k = self.index.max_context(int(rng.integers(self.context_range[0], self.context_range[1] + 1)))
        # 12 images per object in all (thesis), fewer where the objects have fewer (tiny presets)
        images = min(self.images_per_task, min(len(self.index.tasks[t]) for t in tasks))
        return self.index.batch(tasks, k, max(1, images - k), rng)[0]


def eval_pose_batches(
    index: PoseIndex, k: int, tasks_per_batch: int, only: Collection[int] | None = None
) -> Iterator[tuple[PoseBatch, list[int]]]:
    """Every task once (or those in ``only``) with a fixed context of K images and all its other
    images as targets (tasks with the same image count share a batch). Yields the batch and its
    task numbers."""
    k = index.max_context(k)
    by_count: dict[int, list[int]] = {}
    for task, rows in enumerate(index.tasks):
        if only is None or task in only:
            by_count.setdefault(len(rows), []).append(task)
    for count, tasks in sorted(by_count.items()):
        for first in range(0, len(tasks), tasks_per_batch):
            group = tasks[first : first + tasks_per_batch]
            parts = [index.batch([task], k, count - k, eval_rng(task))[0] for task in group]
            yield (
                PoseBatch(
                    **{
                        name: torch.cat([getattr(p, name) for p in parts])
                        for name in PoseBatch.__dataclass_fields__
                    }
                ),
                group,
            )
