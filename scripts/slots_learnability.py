"""Does a slot host (slot-attention, iodine) with a given init learn on a discovery dataset?

Trains the method as `mvbench run` would (the kind's batches of (seed, step), the registry's
defaults, the dataset's K) and, every ``--eval-every`` steps, scores fg-ARI, ARI, reconstruction
MSE and PSNR, and the mean slot count on a fixed handful of training images (``--images``, the first
of the split) and on the whole ``val_ic`` split; prints one JSON row per evaluation and the training
speed (evaluation excluded). A learnability check, not a benchmark result: the training images are
what the method was fitted on. A host that stays at its step-0 floor has a bug or design fault to
find before any grid (issue #28). ``--input-size`` resizes the images (masks stay as stored).

    nice -n 19 .venv/bin/python scripts/slots_learnability.py --method slot-attention --dataset dsprites \\
        --init kmeans --steps 600 --eval-every 100 [--precision bf16] [--hparam lr=4e-4] [--json out.json]
"""

# ruff: noqa: I001
from __future__ import annotations

import argparse
import json
import sys
import time

# generators first (hence no import sorting here): its portable NumPy settings, so that data made
# here matches the registry's pins
import generators  # noqa: F401
import numpy as np
import torch

from baselines.api import PRECISIONS, TaskSpec
from benchmarks.cli import _hparams
from benchmarks.discovery.episodes import TrainImages
from benchmarks.discovery.evaluate import predict_labels, score
from benchmarks.discovery.images import SplitImages
from benchmarks.discovery.task import DiscoveryTask
from benchmarks.environment import torch_threads
from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import ensure_dataset
from benchmarks.task import options_of
from generators.registry import resolve

METRICS = ("fg_ari", "ari", "psnr", "slots")


def subset(data: SplitImages, rows: np.ndarray) -> SplitImages:
    return SplitImages(data.images[rows], data.masks[rows], data.num_objects[rows])


def evaluate(method, data: SplitImages) -> dict[str, float]:
    """fg-ARI, ARI, PSNR, slots (`benchmarks.discovery.evaluate`) and the reconstruction's MSE."""
    labels, recons, counts = predict_labels(method, data, "cpu")
    scores = score(data, labels, recons, counts, METRICS)
    images = data.images.transpose(0, 2, 3, 1).astype(np.float32) / 255.0
    scores["mse"] = float(np.mean((recons - images) ** 2))
    return scores


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="slot-attention")
    parser.add_argument("--dataset", default="dsprites")
    parser.add_argument("--init", default="random")
    parser.add_argument("--preset", default="small")
    parser.add_argument("--images", type=int, default=16, help="training images scored")
    parser.add_argument("--train-images", type=int, default=None,
                        help="train on the split's first N images only (the overfitting check; default: all)")
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--eval-every", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--precision", default="fp32", choices=PRECISIONS)
    parser.add_argument("--input-size", type=int, default=None,
                        help="resize the images to this side (default: the kind's for the dataset)")
    parser.add_argument("--hparam", action="append", metavar="KEY=VALUE")
    parser.add_argument("--json", default=None, help="write the curve here")
    args = parser.parse_args(argv)
    bench, entry = DATASETS.get(args.dataset), METHODS.get(args.method)
    options = options_of(DiscoveryTask, bench)
    dataset = ensure_dataset(bench, args.preset, log=lambda m: print(m, file=sys.stderr))
    size = args.input_size or options.input_size
    train, val = (SplitImages.load(dataset, s, size) for s in ("train", "val_ic"))
    if args.train_images is not None:
        if not 1 <= args.train_images <= len(train):
            parser.error(f"--train-images must be 1-{len(train)}, got {args.train_images}")
        train = subset(train, np.arange(args.train_images))
    fixed = subset(train, np.arange(min(args.images, len(train))))
    hparams = {"slots": options.slots, **entry.defaults.get(args.dataset, {}), "init": args.init,
               **_hparams(args.hparam)}
    curve = []
    with torch_threads(args.threads):
        torch.manual_seed(args.seed)
        spec = TaskSpec(tuple(train.images.shape[1:]), 0, "vector")
        method = resolve(entry.ref)(spec, hparams, args.seed, precision=args.precision)
        episodes = TrainImages(train, args.seed, args.steps, 0, options.batch_size)
        print(f"{args.method} init={args.init} ({args.precision}) on {args.dataset} ({args.preset}): "
              f"{len(train)} train images ({len(fixed)} scored), {len(val)} val_ic, "
              f"batch {options.batch_size}, "
              f"hparams {json.dumps(method.hparams, sort_keys=True)}", file=sys.stderr, flush=True)
        training, losses = 0.0, []
        for step in range(args.steps + 1):
            if step % args.eval_every == 0 or step == args.steps:
                row = {"step": step, "train_s": round(training, 1),
                       "loss": round(float(np.mean(losses)), 5) if losses else None,
                       "lr": method.schedule.get_last_lr()[0],
                       **{f"train_{k}": v for k, v in evaluate(method, fixed).items()},
                       **{f"val_{k}": v for k, v in evaluate(method, val).items()}}
                losses = []
                curve.append(row)
                shown = {k: float(f"{v:.4g}") if isinstance(v, float) else v for k, v in row.items()}
                print(json.dumps(shown), flush=True)
            if step < args.steps:
                start = time.perf_counter()
                losses.append(method.train_step(episodes[step])["loss"])
                training += time.perf_counter() - start
    rate = args.steps * options.batch_size / max(training, 1e-9)
    print(f"training: {rate:.2f} images/s ({training / max(args.steps, 1):.3f} s/step, batch loading "
          "included, evaluation excluded)", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"args": vars(args), "hparams": method.hparams, "images_per_s": rate, "curve": curve},
                      f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
