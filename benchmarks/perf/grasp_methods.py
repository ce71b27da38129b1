"""The grasping methods: training tasks/s per method, and closed-loop trials/s per simulator.

Training: the registry's batches of Letters (10 objects, K drawn from 0-15, 15 targets, 32x32
crops), built first so that a figure is the method alone (forward, loss, backward, optimiser step),
on one thread (the grasp kind's default); one untimed step first. The K of the timed steps is that
of the training draws (mean 7.5), so methods whose cost grows with K (IGML) are timed as they train.

Closed loop: `benchmarks.grasp.closed_loop` with an untrained DexNet on test objects: per trial,
20 candidates cropped and scored, the best executed in the object's simulator (pybullet for
Letters, mujoco for Bottles) and, for Bottles, in pybullet too (the cross-engine closed loop, the
grasp option ``cross_engine``), both context modes; building each simulator is included.
"""

from __future__ import annotations

import time

import torch

from benchmarks.perf import Figure

METHODS = ("dexnet", "igml", "condex")  # random grasping trains nothing


def run(quick: bool = False) -> list[Figure]:
    from benchmarks.grasp.closed_loop import run_closed_loop
    from benchmarks.grasp.task import GraspTask
    from benchmarks.registry import DATASETS
    from benchmarks.registry import METHODS as ENTRIES
    from benchmarks.runner import ensure_dataset
    from benchmarks.task import Plan
    from generators.registry import resolve

    preset = "tiny" if quick else "small"
    torch.set_num_threads(GraspTask.default_threads)  # as `mvbench run` does
    out = []
    tasks = {}
    for name in ("letters", "bottles"):
        bench = DATASETS.get(name)
        tasks[name] = GraspTask(bench, ensure_dataset(bench, preset, log=lambda m: None), Plan())
    task, bench = tasks["letters"], DATASETS.get("letters")
    steps = 3 if quick else 40
    episodes = task.train_episodes(0, steps + 1, 0)
    batches = [episodes[i] for i in range(steps + 1)]
    for name in METHODS:
        entry = ENTRIES.get(name)
        method = resolve(entry.ref)(task.spec, entry.defaults.get(bench.name, {}), 0, "cpu")
        method.train_step(batches[0])
        start = time.perf_counter()
        for batch in batches[1:]:
            method.train_step(batch)
        seconds = time.perf_counter() - start
        case = f"{name} on letters {preset} (10 objects, K 0-15, 15 targets, 1 thread)"
        out.append(Figure(case, "training", steps * len(batch.target_z) / seconds, "tasks/s"))
    objects = 1 if quick else 4
    dexnet = resolve(ENTRIES.get("dexnet").ref)(task.spec, {}, 0, "cpu")
    for name, engine, cross in (("letters", "pybullet", None), ("bottles", "mujoco", None),
                                ("bottles", "pybullet", "pybullet")):
        loop = run_closed_loop(dexnet, tasks[name].indexes["test_cc"], 5, 20, "cpu",
                               tasks=list(range(objects)), engine=cross)
        trials = sum(o.size for o in loop.outcomes.values())
        case = (f"closed loop, {name} ({engine}{', cross-engine' if cross else ''}), {objects} objects x "
                f"{trials // objects} trials, 20 candidates")
        out.append(Figure(case, "trials", trials / loop.seconds, "trials/s"))
    return out
