"""One split of a discovery dataset in memory: its images at the model's input size and its label maps
as stored, decoded once (every image is drawn many times in training; a small set is tens of MB).

Images are resized with OpenCV's area filter where the kind's ``input_size`` is smaller than the
stored one (clevr and chairs: 128 -> 64 px on a CPU); label maps stay at the stored size, and the
predicted masks are upsampled to it for scoring (`benchmarks.discovery.evaluate`).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import torch

from generators.dataset import Dataset
from generators.errors import UsageError


@dataclass(frozen=True)
class SplitImages:
    images: np.ndarray  # (N, 3, h, w) uint8 RGB at the input size
    masks: np.ndarray  # (N, H, W) uint8 label maps as stored, 0 the background
    num_objects: np.ndarray  # (N,) int64

    @classmethod
    def load(cls, dataset: Dataset, split: str, size: int | None) -> SplitImages:
        missing = [c for c in ("image", "mask", "num_objects") if c not in dataset.features]
        if missing:
            raise UsageError(
                f"{dataset.card.name} has no {missing[0]!r} column: not an object-discovery dataset"
            )
        images, masks, counts = [], [], []
        for row in dataset.iter_rows(split, ["image", "mask", "num_objects"]):
            image = row["image"]
            if size is not None and image.shape[:2] != (size, size):
                image = cv2.resize(image, (size, size), interpolation=cv2.INTER_AREA)
            # contiguous CHW: a channels-last batch sends torch's transposed convolutions down a
            # CPU path hundreds of times slower
            images.append(np.ascontiguousarray(image.transpose(2, 0, 1)))
            masks.append(np.asarray(row["mask"]))
            counts.append(row["num_objects"])
        return cls(np.stack(images), np.stack(masks), np.asarray(counts, np.int64))

    def __len__(self) -> int:
        return len(self.images)

    def batch(self, rows: np.ndarray) -> torch.Tensor:
        """(len(rows), 3, h, w) float32 in [0, 1]."""
        return torch.from_numpy(self.images[rows].astype(np.float32) / 255.0)
