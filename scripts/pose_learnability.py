"""Can a keypoint-voting pose method (gaml, vanilla-ml, ffb6d-lite) fit its own training images?

Trains the method on the first ``--objects`` training objects of a benchmark dataset and scores it
on those same objects' training images (a fixed context of ``eval_context`` images, the others as
targets) every ``--eval-every`` steps: ADD(-S)-0.1d, ADD(-S), the keypoint-offset error at the true
object points beside that of predicting no offset, and the segmentation's precision and recall.
A method that cannot overfit a few objects has a bug or a design fault to find before any budget
question (issue #26). With ``--objects 0`` it trains on every training object, and ``--score-split
val_ic`` scores the validation split instead (for choosing a lever on val_ic, never on a test split),
of ``--score-data DIR`` where given (a dataset with other objects in val_ic: two training sets
compared on the same validation objects).
Beside the pose metrics it prints the mean translation error (m) and the rotation error (degrees,
the angle of R_gt^T R, which counts a symmetric object's equivalent poses as errors).

    .venv/bin/python scripts/pose_learnability.py --method gaml --dataset mcms-occlusion --preset small \\
        --objects 4 --steps 600 --eval-every 100 [--hparam lr=3e-3] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
import torch

from baselines.api import TaskSpec
from benchmarks.cli import _hparams
from benchmarks.environment import torch_threads
from benchmarks.pose.episodes import PoseIndex, PoseTrainEpisodes, eval_pose_batches
from benchmarks.pose.evaluate import per_image_errors, summarise
from benchmarks.pose.task import PoseTask
from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import ensure_dataset
from benchmarks.task import options_of
from generators.dataset import open_dataset
from generators.registry import resolve


def restrict(index: PoseIndex, objects: int) -> PoseIndex:
    """The index cut to its first ``objects`` tasks (in the index's sorted order)."""
    if objects:
        index.tasks, index.task_keys = index.tasks[:objects], index.task_keys[:objects]
    return index


def score(method, index: PoseIndex, context: int, tasks_per_batch: int) -> dict[str, float]:
    errors: dict[str, list[np.ndarray]] = {}
    counts = np.zeros(3)  # true positives, predicted, true
    offset_error, zero_error, translation, rotation = [], [], [], []
    with torch.no_grad():
        for batch, tasks in eval_pose_batches(index, context, tasks_per_batch):
            pred, l1 = method.predict_with_offset_error(batch)
            features, z = method._prediction_set(batch)
            predicted = torch.sigmoid(method.net.segment(features, z)) > 0.5
            true = batch.target_seg > 0.5
            counts += [float((predicted & true).sum()), float(predicted.sum()), float(true.sum())]
            zero = (batch.target_offsets[true].abs().sum(-1)).mean(-1)
            zero_error.append(zero.numpy())
            offset_error.append(l1.numpy().ravel())
            pred = pred.double().numpy()
            for b, task in enumerate(tasks):
                R, t = pred[b, :, :9].reshape(-1, 3, 3), pred[b, :, 9:12]
                R_gt, t_gt = batch.target_R[b].double().numpy(), batch.target_t[b].double().numpy()
                e = per_image_errors(index, task, R, t, R_gt, t_gt)
                translation.append(np.linalg.norm(t - t_gt, axis=-1))
                cos = (np.einsum("nji,nji->n", R_gt, R) - 1) / 2  # trace(R_gt^T R)
                rotation.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
                for key, value in e.items():
                    errors.setdefault(key, []).append(value)
    metrics = summarise({k: np.concatenate(v) for k, v in errors.items()})
    metrics["kp_l1"] = float(np.nanmean(np.concatenate(offset_error)))
    metrics["kp_l1_no_offset"] = float(np.concatenate(zero_error).mean())
    metrics["translation_m"] = float(np.concatenate(translation).mean())
    metrics["rotation_deg"] = float(np.concatenate(rotation).mean())
    metrics["seg_precision"] = float(counts[0] / max(counts[1], 1))
    metrics["seg_recall"] = float(counts[0] / max(counts[2], 1))
    return metrics


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="gaml")
    parser.add_argument("--dataset", default="mcms-occlusion")
    parser.add_argument("--preset", default="small")
    parser.add_argument("--data", default=None, help="a dataset folder to use instead of the registry's")
    parser.add_argument("--objects", type=int, default=4, help="training objects (0: all)")
    parser.add_argument("--score-split", default="train", choices=("train", "val_ic"),
                        help="train: the trained objects' own images; val_ic: the validation split")
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--eval-every", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--points", type=int, default=None,
                        help="seed points per image (default: the registry's)")
    parser.add_argument("--score-data", default=None, help="a dataset folder whose --score-split is scored")
    parser.add_argument("--precision", default="fp32", choices=("fp32", "bf16"))
    parser.add_argument("--hparam", action="append", metavar="KEY=VALUE")
    parser.add_argument("--json", default=None, help="write the curve here")
    args = parser.parse_args(argv)
    bench = DATASETS.get(args.dataset)
    entry = METHODS.get(args.method)
    options = options_of(PoseTask, bench)
    data = (open_dataset(args.data) if args.data
            else ensure_dataset(bench, args.preset, log=lambda m: print(m, file=sys.stderr)))
    points = args.points or options.points
    if args.objects < 0:
        parser.error("--objects must be >= 0")
    index = restrict(PoseIndex(data, "train", points, size=options.input_size), args.objects)
    if args.score_data and args.score_split == "train":
        parser.error("--score-data needs --score-split val_ic")
    scored = index if args.score_split == "train" else PoseIndex(
        open_dataset(args.score_data) if args.score_data else data, args.score_split, points,
        size=options.input_size)
    hparams = {**entry.defaults.get(args.dataset, {}), **_hparams(args.hparam)}
    w, h = index.size
    curve = []
    with torch_threads(args.threads):
        method = resolve(entry.ref)(TaskSpec((3, h, w), 12, "vector"), hparams, args.seed,
                                          precision=args.precision)
        episodes = PoseTrainEpisodes(index, args.seed, args.steps, bench.tasks_per_batch, bench.context_range,
                                     options.images_per_task)
        start = time.perf_counter()
        for step in range(args.steps + 1):
            if step % args.eval_every == 0 or step == args.steps:
                metrics = {"step": step, "seconds": round(time.perf_counter() - start, 1),
                           **score(method, scored, bench.eval_context, bench.tasks_per_batch)}
                curve.append(metrics)
                print(json.dumps({k: round(v, 4) if isinstance(v, float) else v for k, v in metrics.items()}),
                      flush=True)
            if step < args.steps:
                losses = method.train_step(episodes[step])
                if step % 50 == 0:
                    print(f"step {step} " + " ".join(f"{k}={v:.4f}" for k, v in losses.items()),
                          file=sys.stderr, flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"args": vars(args), "hparams": hparams, "curve": curve}, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
