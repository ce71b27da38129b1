"""Training batches of the discovery kind: ``batch_size`` train images drawn by (seed, step), no labels."""

from __future__ import annotations

import torch

from baselines.api import DiscoveryBatch
from benchmarks.discovery.images import SplitImages
from benchmarks.sampling import step_rng


class TrainImages(torch.utils.data.Dataset):
    """Item i: the batch of training step ``start + i``, a function of (seed, step) only."""

    def __init__(self, data: SplitImages, seed: int, steps: int, start: int, batch_size: int) -> None:
        self.data, self.seed, self.start, self.stop, self.batch_size = data, seed, start, steps, batch_size

    def __len__(self) -> int:
        return max(0, self.stop - self.start)

    def __getitem__(self, i: int) -> DiscoveryBatch:
        if not 0 <= i < len(self):  # the end of iteration, as the sequence protocol asks
            raise IndexError(i)
        rng = step_rng(self.seed, self.start + i)
        return DiscoveryBatch(self.data.batch(rng.choice(len(self.data), self.batch_size)))
