"""6D-pose methods on MCMS: training tasks/s and CPU inference latency per image.

The registry's settings for the mcms benchmarks (hidden 64, 256 seed points, 128x96 RGB input,
4 tasks per step of 12 images, K drawn from 2-8) on the tiny Occlusion-MCMS set (generated under
$MVSUITE_HOME if missing). Training: steps of the benchmark's own episodes (decoding and point
sampling included). Latency: ``predict`` on one task with K = 4 context images, per target image
(context encoding included, as a deployed few-shot estimator would pay it once per object).
"""

from __future__ import annotations

import time

import torch

from benchmarks.perf import Figure


def run(quick: bool = False) -> list[Figure]:
    from benchmarks.pose.episodes import eval_pose_batches
    from benchmarks.pose.task import PoseTask
    from benchmarks.registry import DATASETS, METHODS
    from benchmarks.runner import ensure_dataset
    from benchmarks.task import Plan, options_of
    from generators.registry import resolve

    torch.set_num_threads(PoseTask.default_threads)  # as `mvbench run` does
    bench = DATASETS.get("mcms-occlusion")
    task = PoseTask(bench, ensure_dataset(bench, "tiny", log=lambda m: None), Plan())
    steps = 3 if quick else 12
    out = []
    for name in ("gaml", "vanilla-ml", "ffb6d-lite"):
        entry = METHODS.get(name)
        method = resolve(entry.ref)(task.spec, entry.defaults.get(bench.name, {}), 0, "cpu")
        episodes = task.train_episodes(0, steps + 1, 0)
        method.train_step(episodes[0])  # first-call allocations
        start = time.perf_counter()
        for i in range(1, steps + 1):
            method.train_step(episodes[i])
        seconds = time.perf_counter() - start
        size = f"{task.spec.input_shape[2]}x{task.spec.input_shape[1]}"
        threads = torch.get_num_threads()
        case = (f"{name} on mcms-occlusion tiny ({options_of(PoseTask, bench).points} points, {size}, "
                f"hidden {method.hparams['hidden']}, {threads} threads)")
        out.append(Figure(case, "training", steps * bench.tasks_per_batch / seconds, "tasks/s"))
        batch, _ = next(eval_pose_batches(task.indexes["test_cc"], 4, 1))
        with torch.no_grad():
            method.predict(batch)
            start = time.perf_counter()
            repeats = 2 if quick else 5
            for _ in range(repeats):
                method.predict(batch)
            per_image = (time.perf_counter() - start) / repeats / batch.target_rgb.shape[1]
        out.append(Figure(case, "inference per image (K = 4 context)", 1000.0 * per_image, "ms"))
    return out
