"""How hard is the closed loop? Its grasp accuracy against the candidates scored per trial.

For one grasp benchmark dataset's test splits (as `mvbench run` evaluates them: 30 trials per
object, the same seeded candidates for every method), the closed-loop accuracy (Eq. 7.4) of
``random`` (a uniformly random candidate), of a method at its initialisation (``untrained``) and of
a trained checkpoint (``--checkpoint``, a run's ``best.pt``, with the hyperparameters of its record
``--record``), for each number of candidates in ``--candidates``, in the dataset's own simulator or
in ``--engine``. With one candidate every method executes the same grasp: the fresh candidates'
positive rate, and from those outcomes the best-of-c oracle (an unbiased estimate of the accuracy of
always executing a successful candidate when one of c fresh ones is, ``1 - C(f, c) / C(n, c)`` per
object with f failures in n trials): the ceiling any method has at c candidates. Prints one row per
(candidates, method, context mode), the oracle rows, and the trials per second.

    MVSUITE_HOME=... nice -n 19 .venv/bin/python scripts/grasp_candidates.py bottles --preset small \
        --checkpoint runs/condex/bottles-small/seed-0.ckpt/best.pt \
        --record runs/condex/bottles-small/seed-0.json --candidates 1,2,5,20
"""

# ruff: noqa: I001
from __future__ import annotations

import argparse
import json
from math import comb

# generators first (hence no import sorting here): its portable NumPy settings
import generators  # noqa: F401
import numpy as np
import torch

from benchmarks.grasp.closed_loop import run_closed_loop
from benchmarks.grasp.task import GraspTask
from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import ensure_dataset
from benchmarks.task import TEST_SPLITS, Plan
from generators.registry import resolve


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset")
    parser.add_argument("--preset", default="small")
    parser.add_argument("--checkpoint", help="a run's best.pt (its method: the record's)")
    parser.add_argument("--record", help="the run's record, for the method and its hyperparameters")
    parser.add_argument("--candidates", default="1,2,5,20")
    parser.add_argument("--methods", default="random,untrained,trained")
    parser.add_argument("--oracle", default="", help="more candidate counts for the oracle rows (with 1)")
    parser.add_argument("--engine", help="run the closed loop in this simulator (default: the dataset's)")
    parser.add_argument("--context", type=int, default=5, help="the fixed context's recorded trials")
    args = parser.parse_args()
    torch.set_num_threads(1)
    bench = DATASETS.get(args.dataset)
    task = GraspTask(bench, ensure_dataset(bench, args.preset, log=print), Plan())
    record = json.loads(open(args.record).read()) if args.record else None
    entry = METHODS.get(record["method"]) if record else None
    cls = resolve(entry.ref) if entry else None
    hparams = {k: record["config"][k] for k in cls.defaults if k in record["config"]} if record else {}

    def build(name: str):
        if name == "random":
            return resolve(METHODS.get("random").ref)(task.spec, {}, 0, "cpu")
        if cls is None:
            raise SystemExit(f"{name} needs --record (and --checkpoint for trained)")
        method = cls(task.spec, hparams, 0, "cpu")
        if name == "trained":
            method.load_state_dict(torch.load(args.checkpoint, weights_only=True)["method"])
        return method

    splits = [s for s in TEST_SPLITS if s in task.indexes]
    sizes = ", ".join(f"{s} {len(task.indexes[s])} objects" for s in splits)
    print(f"{args.dataset} {args.preset}, {sizes}, engine {args.engine or 'own'}, "
          f"method {record['method'] if record else '-'}")
    print("candidates  method     mode         " + "  ".join(f"{s:>7}" for s in splits) + "     all")
    trials, seconds = 0, 0.0
    counts = [int(c) for c in args.candidates.split(",")]
    for count in counts:
        # one candidate: every method executes it, so one row says it all
        for name in (["random"] if count == 1 else args.methods.split(",")):
            method = build(name)
            loops = {s: run_closed_loop(method, task.indexes[s], args.context, count, "cpu",
                                        engine=args.engine) for s in splits}
            trials += sum(o.size for loop in loops.values() for o in loop.outcomes.values())
            seconds += sum(loop.seconds for loop in loops.values())
            for mode in ("fixed", "accumulated"):
                every = np.concatenate([loops[s].outcomes[mode].ravel() for s in splits])
                cells = "  ".join(f"{loops[s].accuracy(mode):7.3f}" for s in splits)
                print(f"{count:>10}  {name:<9}  {mode:<11}  {cells}  {every.mean():6.3f}", flush=True)
            if count == 1:
                for c in sorted(set(counts) | {int(c) for c in args.oracle.split(",") if c}):
                    ceiling = {s: [1 - comb(int((~o).sum()), c) / comb(o.size, c)
                                   for o in loops[s].outcomes["fixed"]] for s in splits}
                    cells = "  ".join(f"{np.mean(ceiling[s]):7.3f}" for s in splits)
                    pooled = np.mean([v for s in splits for v in ceiling[s]])
                    print(f"{c:>10}  {'oracle':<9}  {'best of c':<11}  {cells}  {pooled:6.3f}", flush=True)
    print(f"\n{trials} executed grasps in {seconds:.0f} s: {trials / seconds:.2f} trials/s "
          "(simulation, sampling and scoring; one process, one thread)")


if __name__ == "__main__":
    main()
