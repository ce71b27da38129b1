"""`TaskIndex`: one split of a dataset grouped into tasks, its input and label columns held in
memory undecoded (PNG or EXR bytes, labels), decoding only the rows an episode picks.

Every task kind whose inputs are per-sample images or float maps builds its episodes on it: image
columns (`generators.features.Image`) load as float32 in [0, 1], float-map columns
(`generators.features.FloatMap`: depth in metres, EXR) as the float32 values they store.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np

from benchmarks.sampling import pick_rows
from generators.dataset import Dataset
from generators.errors import UsageError
from generators.features import FloatMap, Image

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


def _exr_decoder(feature: FloatMap):
    """EXR bytes -> (C, H, W) float32, through the feature's own decoder."""

    def decode(data: bytes) -> np.ndarray:
        values = feature.decode(data)
        return np.ascontiguousarray(values[None] if values.ndim == 2 else values.transpose(2, 0, 1))

    return decode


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
        self._decoders = {}
        for name in inputs:
            feature = dataset.features.get(name)
            if isinstance(feature, Image):
                self._decoders[name] = _imdecode
            elif isinstance(feature, FloatMap):
                self._decoders[name] = _exr_decoder(feature)
            else:
                raise UsageError(f"{name!r} is not an image or float-map column of {dataset.card.name}")
        table = dataset.read_table(split, [*inputs, label, *task_key])
        self.inputs = list(inputs)
        self.cache_bytes = cache_bytes
        self._cache: dict[str, dict[int, np.ndarray]] = {n: {} for n in inputs}
        self._cached_bytes = 0
        self._media = {}
        for name in inputs:
            column = table.column(name).combine_chunks()
            self._media[name] = column.field("bytes") if self._decoders[name] is _imdecode else column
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
        """(C, H, W) arrays of ``rows`` (uint8/uint16 images, float32 maps), cached or decoded now."""
        cache = self._cache[name]
        missing = [r for r in dict.fromkeys(rows.tolist()) if r not in cache]
        fresh: dict[int, np.ndarray] = {}
        if missing:
            column, decode = self._media[name], self._decoders[name]
            fresh = dict(zip(missing, _decode_pool().map(decode, (column[r].as_py() for r in missing)),
                             strict=True))
            for row, pixels in fresh.items():
                if self._cached_bytes + pixels.nbytes <= self.cache_bytes:
                    cache[row] = pixels
                    self._cached_bytes += pixels.nbytes
        return [cache[r] if r in cache else fresh[r] for r in rows.tolist()]

    def inputs_of(self, rows: np.ndarray) -> np.ndarray:
        """(*rows.shape, C, H, W) float32, the input columns stacked on the channel axis: images in
        [0, 1], float maps as stored.

        The hot path of training. Decoded inputs are kept (images as compact uint8 CHW) up to
        ``cache_bytes`` per process, because training draws every sample many times; PNGs are
        decoded by OpenCV and EXRs by OpenEXR on a thread pool (both release the GIL)."""
        flat = rows.ravel()
        planes = []
        for name in self.inputs:
            pixels = np.stack(self._decoded(name, flat))
            if pixels.dtype == np.float32:
                planes.append(pixels)
                continue
            scale = np.float32(1.0 / (65535.0 if pixels.dtype == np.uint16 else 255.0))
            planes.append(pixels.astype(np.float32) * scale)
        out = planes[0] if len(planes) == 1 else np.concatenate(planes, axis=1)
        return out.reshape(*rows.shape, *out.shape[1:])

    def pick(self, tasks: Sequence[int], k: int, t: int, rng: np.random.Generator) -> np.ndarray:
        """(B, K+T) row numbers: K context then T target rows of each task, drawn without
        replacement (targets repeat only when a task has fewer than K+T samples)."""
        return np.stack([pick_rows(self.tasks[task], k, t, rng, self.task_keys[task]) for task in tasks])
