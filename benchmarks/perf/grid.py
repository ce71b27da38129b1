"""The chapter-3 reproduction grid's speed: what one ``mvbench run`` at the ``small`` preset costs.

For each (method, dataset, augmentation) of `scripts/reproduce_chapter3.sh` that costs differently
(the aggregators mean, max and BA cost the same to within 10 %, see the ``training`` case), the
seconds per training step through the runner's path (episode loading, the augmentation hooks,
``train_step``; after 20 untimed warm-up steps), one validation pass, and the final evaluation: the
test splits, the error against context size (K = 1..25) and the clustering. A run of N steps then
takes about N * step + 10 * validation + final evaluation. ``--quick`` uses the tiny presets and
fewer steps. Before each configuration a calibration figure (CNP max on the ``training`` case's
batch, 11-12 tasks/s on a quiet 2-core VM) says how loaded the machine was, so that figures taken
on a shared machine can be scaled to a quiet one.
"""

from __future__ import annotations

import math
import time

import torch

from benchmarks.perf import Figure

# (dataset, method, hyperparameters, flags): the grid's distinct costs
CONFIGS = (
    ("distractor", "cnp", {}, ("da",)),
    ("distractor", "cnp", {"fcl_weight": 1}, ("da",)),
    ("distractor", "maml", {}, ("da",)),
    ("shapenet1d", "cnp", {"aggregator": "ca"}, ("da",)),
    ("shapenet1d", "maml", {}, ("da",)),
    ("shapenet2d", "cnp", {"aggregator": "ca"}, ("dr",)),
    ("shapenet2d", "maml", {}, ("dr",)),
    ("pascal1d", "cnp", {"aggregator": "mean"}, ("mr",)),
    ("pascal1d", "maml", {}, ("mr",)),
)
WARM_UP = 20


def calibration() -> float:
    """CNP (max) tasks/s on the ``training`` case's batch (11-12 on a quiet 2-core VM, PERF.md)."""
    from baselines.api import TaskSpec
    from baselines.cnp import CNP
    from benchmarks.perf.training import tasks_per_second, thesis_batch

    torch.manual_seed(0)
    return tasks_per_second(CNP(TaskSpec((1, 128, 128), 1, "angle", 2 * math.pi), {}), thesis_batch(), 3)


def measure(dataset: str, method_name: str, overrides: dict, flags: tuple[str, ...], preset: str,
            steps: int) -> dict[str, float]:
    """Seconds per training step, per validation pass and for the final evaluation of one config,
    through the task kind's own episodes, evaluation and analyses (as `mvbench run`)."""
    from benchmarks.runner import RunConfig, ensure_dataset, prepare
    from benchmarks.task import TEST_SPLITS

    cfg = RunConfig(method_name, dataset, preset, steps=3000, hparams=overrides, **dict.fromkeys(flags, True))
    prepared = prepare(cfg)
    bench = prepared.bench
    data = ensure_dataset(bench, preset, log=lambda m: None)
    task = prepared.task_class(bench, data, prepared.plan)
    torch.manual_seed(0)
    hparams = {**prepared.entry.defaults.get(dataset, {}), **overrides, **prepared.plan.hparams}
    method = prepared.method_class(task.spec, hparams, 0, "cpu")
    episodes = task.train_episodes(0, steps + WARM_UP, 0)
    for i in range(WARM_UP):  # the decode cache and the first DR bank
        method.train_step(episodes[i])
    start = time.perf_counter()
    for i in range(WARM_UP, WARM_UP + steps):
        method.train_step(episodes[i])
    step = (time.perf_counter() - start) / steps
    start = time.perf_counter()
    task.evaluate(method, "val_ic", "cpu")
    validation = time.perf_counter() - start
    start = time.perf_counter()
    for split in task.eval_splits:  # as the runner scores them
        if split in TEST_SPLITS:
            task.evaluate(method, split, "cpu")
    task.analyses(method, "cpu")
    return {"step": step, "validation": validation, "final": time.perf_counter() - start}


def run(quick: bool = False) -> list[Figure]:
    preset, steps = ("tiny", 5) if quick else ("small", 40)
    figures = []
    for dataset, method, overrides, flags in CONFIGS[:2] if quick else CONFIGS:
        name = method + "".join(f" {k}={v}" for k, v in overrides.items()) + "".join(f" +{f}" for f in flags)
        case = f"grid {dataset} ({preset}, {steps} steps after {WARM_UP})"
        figures.append(Figure(case, f"{name}: calibration, CNP (max) on the training case", calibration(),
                              "tasks/s", "11-12 on a quiet machine"))
        t = measure(dataset, method, overrides, flags, preset, steps)
        figures += [Figure(case, f"{name}: train step", t["step"], "s"),
                    Figure(case, f"{name}: validation pass", t["validation"], "s"),
                    Figure(case, f"{name}: final evaluation (tests, curve, clustering)", t["final"], "s")]
    return figures
