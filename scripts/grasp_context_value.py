"""How much can a grasp context tell about an object beyond its depth crops? A diagnostic.

A context-free model (a trained ``dexnet`` run) scores every grasp of the fixed evaluation draws of a
split. Per object, one extra parameter is then fitted, a shift b of the model's logit (the simplest
"this object is heavier / more slippery than it looks" correction, the information a CNP's mean
representation can carry at most as a per-object offset):

- ``context``: b fitted by maximum likelihood on the object's first K context grasps (their outcomes
  known), applied to its targets: what K labelled grasps buy a context-free model;
- ``oracle``: b fitted on the targets themselves: the ceiling of any per-object shift.

If even the oracle shift barely lowers the error rate, the outcomes of one object's grasps share
little beyond what the crop shows (the physics' heterogeneity does not show through at this size),
and a method that ignores its context loses nothing. A diagnostic, not a benchmark record.

    nice -n 19 .venv/bin/python scripts/grasp_context_value.py letters --split test_cc \
        --checkpoint runs/chapter7/dexnet/letters-small/seed-0.ckpt/best.pt \
        --record runs/chapter7/dexnet/letters-small/seed-0.json --contexts 1,5,10,20
"""

# ruff: noqa: I001
from __future__ import annotations

import argparse
import json

# generators first (hence no import sorting here): its portable NumPy settings
import generators  # noqa: F401
import numpy as np
import torch

from benchmarks.grasp.episodes import eval_batches, largest_context
from benchmarks.grasp.task import GraspTask
from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import ensure_dataset
from benchmarks.task import Plan
from generators.registry import resolve


def shift(logits: np.ndarray, outcomes: np.ndarray, prior: float = 1.0) -> float:
    """The logit shift b maximising the likelihood of ``outcomes`` under sigmoid(logits + b), with a
    Gaussian prior N(0, prior^2) on b (so one or two grasps do not give an infinite shift); Newton."""
    b = 0.0
    for _ in range(50):
        p = 1 / (1 + np.exp(-(logits + b)))
        grad = np.sum(outcomes - p) - b / prior**2
        hess = -np.sum(p * (1 - p)) - 1 / prior**2
        step = grad / hess
        b -= step
        if abs(step) < 1e-8:
            break
    return b


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset")
    parser.add_argument("--preset", default="small")
    parser.add_argument("--split", default="test_cc")
    parser.add_argument("--checkpoint", required=True, help="a dexnet run's best.pt")
    parser.add_argument("--record", required=True, help="its record (method and hyperparameters)")
    parser.add_argument("--contexts", default="1,5,10,20", help="K values fitted from the context")
    parser.add_argument("--prior", type=float, default=1.0, help="sd of the shift's Gaussian prior")
    args = parser.parse_args()
    torch.set_num_threads(1)
    record = json.loads(open(args.record).read())
    entry = METHODS.get(record["method"])
    cls = resolve(entry.ref)
    bench = DATASETS.get(args.dataset)
    task = GraspTask(bench, ensure_dataset(bench, args.preset), Plan())
    hparams = {k: record["config"][k] for k in cls.defaults if k in record["config"]}
    method = cls(task.spec, hparams, 0)
    method.load_state_dict(torch.load(args.checkpoint, weights_only=True)["method"])
    index = task.indexes[args.split]
    largest = largest_context(index, 20)
    sizes = [k for k in map(int, args.contexts.split(",")) if k <= largest]
    context_logits, context_y, target_logits, target_y = [], [], [], []
    with torch.no_grad():
        for batch in eval_batches(index, largest, bench.tasks_per_batch):
            context_logits.append(method._logits(batch.context_depth, batch.context_z)[..., 0].numpy())
            target_logits.append(method._logits(batch.target_depth, batch.target_z)[..., 0].numpy())
            context_y.append(batch.context_y[..., 0].numpy())
            target_y.append(batch.target_y[..., 0].numpy())
    cl, cy = np.concatenate(context_logits), np.concatenate(context_y)
    tl, ty = np.concatenate(target_logits), np.concatenate(target_y)

    def error(logits: np.ndarray) -> float:
        return float(np.mean((logits > 0) != (ty > 0.5)))

    def nll(logits: np.ndarray) -> float:
        return float(np.mean(np.logaddexp(0, logits) - ty * logits))

    print(f"{record['method']} on {args.dataset} {args.split} ({args.preset}): {len(tl)} objects x "
          f"{tl.shape[1]} targets; positive rate {ty.mean():.3f}; shift prior sd {args.prior}")
    print("| per-object logit shift | error rate | target NLL | mean abs shift |")
    print("| --- | ---: | ---: | ---: |")
    print(f"| none (the model alone) | {error(tl):.3f} | {nll(tl):.3f} | 0 |")
    for k in sizes:
        b = np.array([shift(cl[i, :k], cy[i, :k], args.prior) for i in range(len(tl))])
        print(f"| fitted on K = {k} context grasps | {error(tl + b[:, None]):.3f} | "
              f"{nll(tl + b[:, None]):.3f} | {np.abs(b).mean():.2f} |")
    b = np.array([shift(tl[i], ty[i], args.prior) for i in range(len(tl))])
    print(f"| oracle (fitted on the targets) | {error(tl + b[:, None]):.3f} | {nll(tl + b[:, None]):.3f} | "
          f"{np.abs(b).mean():.2f} |")


if __name__ == "__main__":
    main()
