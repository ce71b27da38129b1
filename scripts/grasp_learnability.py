"""Does a grasp method fit its training objects? The training-split error rate against steps.

Trains one method on one grasp benchmark dataset (as `mvbench run` builds it: the registry's batches,
the method's smoke-free defaults) and, every ``--every`` steps, scores the grasp error rate at K = 10
on fixed draws of ``--objects`` training objects and on val_ic; prints one row per evaluation and
the training speed (tasks/s, evaluation excluded). A learnability check, not a benchmark result:
the training split is what the method was fitted on.

    MVSUITE_HOME=... nice -n 19 .venv/bin/python scripts/grasp_learnability.py condex letters \
        --preset small --steps 1500 --every 250
"""

# ruff: noqa: I001
from __future__ import annotations

import argparse
import time

# generators first (hence no import sorting here): its portable NumPy settings, so that data made
# here matches the registry's pins
import generators  # noqa: F401
import torch

from benchmarks.grasp.episodes import largest_context
from benchmarks.grasp.evaluate import error_rates
from benchmarks.grasp.task import GraspTask
from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import ensure_dataset
from benchmarks.sampling import train_loader
from benchmarks.task import Plan
from generators.registry import resolve


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("method")
    parser.add_argument("dataset")
    parser.add_argument("--preset", default="small")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--every", type=int, default=250)
    parser.add_argument("--objects", type=int, default=40, help="training objects scored")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(GraspTask.default_threads or 1)
    bench, entry = DATASETS.get(args.dataset), METHODS.get(args.method)
    task = GraspTask(bench, ensure_dataset(bench, args.preset), Plan())
    torch.manual_seed(args.seed)
    method = resolve(entry.ref)(task.spec, entry.defaults.get(args.dataset, {}), args.seed)
    train, val = task.indexes["train"], task.indexes["val_ic"]
    objects = list(range(0, len(train), max(1, len(train) // args.objects)))[:args.objects]
    k = bench.eval_context

    def rates() -> tuple[float, float]:
        sub = _Subset(train, objects)
        (tr,) = error_rates(method, sub, [min(k, largest_context(sub, 20))], largest_context(sub, 20),
                            bench.tasks_per_batch, "cpu")
        (va,) = error_rates(method, val, [min(k, largest_context(val, 20))], largest_context(val, 20),
                            bench.tasks_per_batch, "cpu")
        return tr, va

    print(f"{args.method} on {args.dataset} ({args.preset}): {len(train)} training objects, "
          f"{len(objects)} scored; error rate at K={k}")
    print("| step | train error | val_ic error |\n| --- | --- | --- |")
    print("| 0 | {:.3f} | {:.3f} |".format(*rates()))
    seconds, step = 0.0, 0
    start = time.perf_counter()
    for batch in train_loader(task.train_episodes(args.seed, args.steps, 0)):
        method.train_step(batch)
        step += 1
        if step % args.every == 0 or step == args.steps:
            seconds += time.perf_counter() - start
            print("| {} | {:.3f} | {:.3f} |".format(step, *rates()), flush=True)
            start = time.perf_counter()
    tasks = args.steps * min(bench.tasks_per_batch, len(train))
    print(f"training: {tasks / seconds:.1f} tasks/s ({args.steps / seconds:.2f} steps/s, "
          "batch loading included)")


class _Subset:
    """The first draws of some objects of a `GraspIndex` (the same fixed draws as the full split's)."""

    def __init__(self, index, tasks: list[int]) -> None:
        self.index, self.chosen = index, tasks

    def __len__(self) -> int:
        return len(self.chosen)

    def __getattr__(self, name):
        return getattr(self.index, name)

    @property
    def tasks(self):
        return [self.index.tasks[t] for t in self.chosen]


if __name__ == "__main__":
    main()
