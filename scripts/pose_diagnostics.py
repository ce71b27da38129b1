"""Where a keypoint-voting pose run (gaml, vanilla-ml, ffb6d-lite) loses accuracy, from its record
and best checkpoint, on one split's fixed evaluation episodes:

- segmentation: precision and recall of the points predicted on the queried object;
- offsets: the mean distance (m) between predicted and true offsets to each of the 9 keypoints at
  the object's true points, beside the same for predicting no offset at all (the floor a network
  that learnt nothing beats only by a constant); the last keypoint is the object's centre; and
  the record's ``kp_l1`` (L1 over xyz, mean over keypoints) of predicting no offset;
- ADD(-S) and ADD(-S)-0.1d of the run's poses, and with parts replaced by the truth: true
  segmentation (predicted offsets), true offsets (predicted segmentation), both;
- the translation error (m) of the run's poses.

    .venv/bin/python scripts/pose_diagnostics.py runs/gaml/mcms-occlusion-small/seed-0.json [--split test_cc]

``--split train --objects 38`` scores training objects the same way (each with a fixed context of
its own images): how well the run fits the objects it was trained on, beside how it generalises.

The checkpoint is the record's folder ``seed-N.ckpt/best.pt`` (what the record was evaluated with).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

from baselines.api import KEYPOINTS, TaskSpec
from baselines.gaml.losses import offset_errors, per_image_mean
from baselines.gaml.pose import pose_from_offsets
from benchmarks.pose.episodes import PoseIndex, eval_pose_batches
from benchmarks.pose.evaluate import per_image_errors
from benchmarks.pose.task import PoseTask
from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import ensure_dataset
from benchmarks.task import options_of
from generators.registry import resolve
from leaderboard.records import load_record

RUN_KEYS = ("best_step", "eval_every", "steps", "threads")  # the runner's, not the method's


def diagnose(record_path: Path, split: str, objects: int = 0) -> dict[str, object]:
    record = load_record(record_path)
    bench = DATASETS.get(record.dataset)
    method_class = resolve(METHODS.get(record.method).ref)
    hparams = {k: v for k, v in record.config.items() if k not in RUN_KEYS and k in method_class.defaults}
    options = options_of(PoseTask, bench)
    w, h = options.input_size
    method = method_class(TaskSpec((3, h, w), 12, "vector"), hparams, record.seed)
    best = record_path.with_suffix(".ckpt") / "best.pt"
    method.load_state_dict(torch.load(best, weights_only=True)["method"])
    tested = record.eval_dataset and split != "train"  # --eval-dataset gave the run its test splits
    data = ensure_dataset(DATASETS.get(record.eval_dataset["dataset"]) if tested else bench,
                          record.preset, log=lambda m: None)
    index = PoseIndex(data, split, options.points, size=options.input_size)
    only = None  # every object, or ``objects`` spread evenly over the split's order (by category)
    if 0 < objects < len(index.tasks):
        only = set(np.linspace(0, len(index.tasks) - 1, objects).round().astype(int).tolist())
    counts = np.zeros(3)  # true positives, predicted, true
    offset_error, zero_error, zero_l1, translation = [], [], [], []
    scores: dict[str, list[np.ndarray]] = {k: [] for k in ("run", "true seg", "true offsets", "both true")}
    with torch.no_grad():
        for batch, tasks in eval_pose_batches(index, bench.eval_context, bench.tasks_per_batch, only):
            features, z = method._prediction_set(batch)
            predicted = torch.sigmoid(method.net.segment(features, z)) > 0.5
            true = batch.target_seg > 0.5
            counts += [(predicted & true).sum().item(), predicted.sum().item(), true.sum().item()]
            offsets = method.net.offsets(features, true, z, batch.keypoints)
            offset_error.append((offsets - batch.target_offsets[true]).norm(dim=-1).numpy())
            zero_error.append(batch.target_offsets[true].norm(dim=-1).numpy())
            b, t = true.shape[:2]
            image = torch.arange(b * t).view(b, t, 1).expand(true.shape)[true]
            no_offset = offset_errors(torch.zeros_like(offsets), batch.target_offsets[true])
            zero_l1.append(per_image_mean(no_offset, image, b * t).numpy())
            every = torch.zeros(*true.shape, KEYPOINTS, 3)
            every[true] = offsets
            keypoints = batch.keypoints[:, None].expand(*true.shape[:2], KEYPOINTS, 3)
            fallback = (~predicted.any(-1, keepdim=True)).float() * 1e-6  # vote with all, as predict does
            poses = {"run": method.predict(batch),
                     "true seg": pose_from_offsets(batch.target_points, every, true.float(), keypoints),
                     "true offsets": pose_from_offsets(batch.target_points, batch.target_offsets,
                                                       predicted.float() + fallback, keypoints),
                     "both true": pose_from_offsets(batch.target_points, batch.target_offsets, true.float(),
                                                    keypoints)}
            R_gt, t_gt = batch.target_R.double().numpy(), batch.target_t.double().numpy()
            for name, pose in poses.items():
                pose = pose.double().numpy()
                for b, task in enumerate(tasks):
                    errors = per_image_errors(index, task, pose[b, :, :9].reshape(-1, 3, 3), pose[b, :, 9:],
                                              R_gt[b], t_gt[b])
                    scores[name].append(np.stack([errors["add_or_add_s"], errors["diameter"]], 1))
                    if name == "run":
                        translation.append(np.linalg.norm(pose[b, :, 9:] - t_gt[b], axis=1))
    translation = np.concatenate(translation)
    out: dict[str, object] = {
        "seg_precision": counts[0] / max(counts[1], 1), "seg_recall": counts[0] / max(counts[2], 1),
        "offset_error": np.concatenate(offset_error).mean(0),
        "zero_offset_error": np.concatenate(zero_error).mean(0),
        "zero_offset_l1": float(np.nanmean(np.concatenate(zero_l1))),
        "translation_error": float(translation.mean()),
        "images": len(translation),
    }
    for name, parts in scores.items():
        both = np.concatenate(parts)
        out[name] = (float(both[:, 0].mean()), float((both[:, 0] < 0.1 * both[:, 1]).mean()))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("records", nargs="+", type=Path, help="run records (seed-N.json)")
    parser.add_argument("--split", default="test_cc", choices=("train", "val_ic", "test_ic", "test_cc"))
    parser.add_argument("--objects", type=int, default=0, help="score this many objects, spread over the "
                        "split (0: all)")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    for path in args.records:
        if not path.with_suffix(".ckpt").joinpath("best.pt").exists():
            print(f"error: {path}: no checkpoint {path.with_suffix('.ckpt')}/best.pt", file=sys.stderr)
            return 2
        d = diagnose(path, args.split, args.objects)
        print(f"{path} ({args.split}, {d['images']} target images)")
        print(f"  segmentation: precision {d['seg_precision']:.3f}, recall {d['seg_recall']:.3f}")
        print("  offset error per keypoint (m):", " ".join(f"{v:.3f}" for v in d["offset_error"]))
        print("  with no offset at all (m):    ", " ".join(f"{v:.3f}" for v in d["zero_offset_error"]))
        print(f"  KP L1 of predicting no offset (m): {d['zero_offset_l1']:.4f}")
        print(f"  translation error (m): {d['translation_error']:.3f}")
        for name in ("run", "true seg", "true offsets", "both true"):
            add, acc = d[name]
            print(f"  {name:13s} ADD(-S) {add:.4f} m, ADD(-S)-0.1d {100 * acc:.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
