"""Training speed: tasks per second through ``train_step`` on a batch shaped like the thesis'.

One batch is 10 tasks of 15 context and 15 target grey 128x128 images with an azimuth label
(ShapeNet1D's shape; Distractor's differs only in the label), built in memory, so the figure is
the method alone: forward, loss, backward and the optimiser step, no episode loading. Each
figure is the fastest of a few timed steps after one untimed warm-up step, on the CPU: the best
step is the least disturbed by other work on a shared machine.
"""

from __future__ import annotations

import math
import time
from typing import Any

import torch

from benchmarks.perf import Figure

TASKS, CONTEXT, TARGETS, IMAGE = 10, 15, 15, (1, 128, 128)


def thesis_batch(seed: int = 0):
    """A random batch of TASKS x (CONTEXT + TARGETS) images in [0, 1] with angles in [0, 2 pi)."""
    from baselines.api import Batch

    g = torch.Generator().manual_seed(seed)
    x = torch.rand(TASKS, CONTEXT + TARGETS, *IMAGE, generator=g)
    y = torch.rand(TASKS, CONTEXT + TARGETS, 1, generator=g) * 2 * math.pi
    return Batch(x[:, :CONTEXT], y[:, :CONTEXT], x[:, CONTEXT:], y[:, CONTEXT:])


def tasks_per_second(method: Any, batch: Any, steps: int) -> float:
    """Tasks/s of the fastest of ``steps`` timed ``method.train_step(batch)`` calls after one warm-up."""
    method.train_step(batch)
    seconds = []
    for _ in range(steps):
        start = time.perf_counter()
        method.train_step(batch)
        seconds.append(time.perf_counter() - start)
    return batch.context_x.shape[0] / min(seconds)


def run(quick: bool = False) -> list[Figure]:
    from baselines.api import TaskSpec
    from baselines.cnp import CNP

    spec = TaskSpec(IMAGE, 1, "angle", 2 * math.pi)
    batch = thesis_batch()
    variants = {"max": {}, "max + FCL": {"fcl_weight": 1.0}}
    if not quick:
        variants = {"mean": {"aggregator": "mean"}, **variants, "BA": {"aggregator": "ba"},
                    "CA": {"aggregator": "ca"}}
    steps = 2 if quick else 5
    case = (f"training ({TASKS} tasks x ({CONTEXT} + {TARGETS}) images of {'x'.join(map(str, IMAGE))}, "
            f"CPU, {torch.get_num_threads()} threads, best of {steps} steps)")
    figures = []
    for label, hparams in variants.items():
        torch.manual_seed(0)
        rate = tasks_per_second(CNP(spec, hparams), batch, steps)
        figures.append(Figure(case, f"CNP ({label}) train_step", rate, "tasks/s"))
    return figures
