"""Seeded streams and row picks that every task kind's episodes share.

A training batch is a pure function of (seed, step) (`step_rng`), so a DataLoader with any number of
workers, or a resumed run, sees the same batches; evaluation episodes come from their own stream
(`eval_rng`, seeded by the task number), apart from every training seed, and never depend on
training.
"""

from __future__ import annotations

import numpy as np
import torch

from generators.errors import UsageError

EVAL_SEED = 2**31 - 1  # the evaluation episodes' own stream, apart from every training seed
CURVE_STREAM = 1  # spawn key of the context-size curve's episodes within EVAL_SEED
DRAW_STREAM = 2  # spawn key of the second and later evaluation draws within EVAL_SEED


def step_rng(seed: int, step: int) -> np.random.Generator:
    """The stream of training step ``step`` of a run seeded ``seed``."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(step,)))


def eval_rng(task: int, stream: tuple[int, ...] = ()) -> np.random.Generator:
    """Task ``task``'s evaluation stream: ``()`` its first test draw (the one draw every record
    before several draws, 2026-12-18, was scored on), ``(DRAW_STREAM, d)`` its test draw d > 0,
    ``(CURVE_STREAM,)`` and ``(CURVE_STREAM, d)`` the context-size curve's draws."""
    return np.random.default_rng(np.random.SeedSequence(EVAL_SEED, spawn_key=(task, *stream)))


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


def train_loader(episodes: torch.utils.data.Dataset, workers: int = 0) -> torch.utils.data.DataLoader:
    """Batches of a map-style dataset whose item i is the batch of one training step, in order."""
    # Its own generator: creating the iterator must not draw from the global torch RNG, which the
    # runner checkpoints (batches themselves depend only on (seed, step)).
    return torch.utils.data.DataLoader(
        episodes,
        batch_size=None,
        shuffle=False,
        num_workers=workers,
        generator=torch.Generator().manual_seed(0),
    )
