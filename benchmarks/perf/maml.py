"""MAML training speed: tasks per second through ``train_step``, and ``vmap`` over tasks against a loop.

The full run uses the thesis-shaped batch of the ``training`` case (10 tasks x (15 + 15) grey
128x128 images, azimuth labels, the default `ConvEncoder`), so its figures compare with CNP's;
``--quick`` uses 4 tasks x (10 + 15) images of 64x64, since one second-order step at 128x128 takes
tens of seconds on a 2-core CPU. Each variant runs with the tasks vectorised (``vmap``) and with the
per-task loop (`MAML.vectorize = False`): same numbers, different speed. Median of the timed steps
after one untimed warm-up step.
"""

from __future__ import annotations

import math

import torch

from benchmarks.perf import Figure


def _batch(tasks: int, context: int, targets: int, side: int):
    from baselines.api import Batch

    g = torch.Generator().manual_seed(0)
    x = torch.rand(tasks, context + targets, 1, side, side, generator=g)
    y = torch.rand(tasks, context + targets, 1, generator=g) * 2 * math.pi
    return Batch(x[:, :context], y[:, :context], x[:, context:], y[:, context:])


def run(quick: bool = False) -> list[Figure]:
    from baselines.api import TaskSpec
    from baselines.maml import MAML
    from benchmarks.perf.training import tasks_per_second

    tasks, context, targets, side = (4, 10, 15, 64) if quick else (10, 15, 15, 128)
    batch = _batch(tasks, context, targets, side)
    spec = TaskSpec((1, side, side), 1, "angle", 2 * math.pi)
    variants = {
        "second order, adapt all": ({}, 1),
        "first order, adapt all": ({"first_order": True}, 1),
        "second order, adapt head": ({"adapt": "head"}, 3),
        "second order, adapt head, MR": ({"adapt": "head", "mr_beta": 1e-7}, 3),
    }
    case = (f"maml ({tasks} tasks x ({context} + {targets}) images of 1x{side}x{side}, 5 inner steps, "
            f"CPU, {torch.get_num_threads()} threads, median after a warm-up step)")
    figures = []
    for label, (hparams, steps) in variants.items():
        rates = {}
        for vectorize in (True, False):
            torch.manual_seed(0)
            method = MAML(spec, hparams)
            method.vectorize = vectorize
            rates[vectorize] = tasks_per_second(method, batch, steps)
        figures += [
            Figure(case, f"MAML ({label}), vmap over tasks", rates[True], "tasks/s"),
            Figure(case, f"MAML ({label}), per-task loop", rates[False], "tasks/s"),
            Figure(case, f"MAML ({label}), speed-up (vmap / loop)", rates[True] / rates[False], "x",
                   "report the ratio"),
        ]
    return figures
