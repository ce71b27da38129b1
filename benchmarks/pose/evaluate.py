"""Scoring 6D-pose predictions on an MCMS split: ADD, ADD-S, ADD(-S) and their 0.1d accuracies,
over the split and per category (the thesis' Tables 4.3 and 4.4).

A prediction is (B, T, 12): R row-major then t, object to camera. Each target image is scored
against its own object's model points (the dataset's mesh), diameter and symmetry tag.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch

from baselines.api import Method
from benchmarks.metrics import pose
from benchmarks.pose.episodes import PoseIndex, eval_pose_batches

LABELS = {
    "add": "ADD (m)",
    "add_s": "ADD-S (m)",
    "add_or_add_s": "ADD(-S) (m)",
    "add_acc_0.1": "ADD-0.1d",
    "add_s_acc_0.1": "ADD-S-0.1d",
    "add_or_add_s_acc_0.1": "ADD(-S)-0.1d",
    "kp_l1": "KP L1 (m)",
}


def per_image_errors(
    index: PoseIndex, task: int, R: np.ndarray, t: np.ndarray, R_gt: np.ndarray, t_gt: np.ndarray
) -> dict[str, np.ndarray]:
    """ADD, ADD-S and ADD(-S) of each of one task's predicted poses, and the diameter."""
    model = index.model(task)
    add = np.atleast_1d(pose.add(R, t, R_gt, t_gt, model.points))
    add_s = np.atleast_1d(pose.add_s(R, t, R_gt, t_gt, model.points))
    return {
        "add": add,
        "add_s": add_s,
        "add_or_add_s": add_s if model.symmetric else add,
        "diameter": np.full(len(add), model.diameter),
    }


def summarise(errors: dict[str, np.ndarray]) -> dict[str, float]:
    """The metrics of a set of images; ``kp_l1`` where the method reports offset errors (the mean
    over the images that have points on the object)."""
    d = errors["diameter"]
    extra = {}
    if "kp_l1" in errors and np.isfinite(errors["kp_l1"]).any():
        extra["kp_l1"] = float(np.nanmean(errors["kp_l1"]))
    return extra | {
        "add": float(errors["add"].mean()),
        "add_s": float(errors["add_s"].mean()),
        "add_or_add_s": float(errors["add_or_add_s"].mean()),
        "add_acc_0.1": pose.add_accuracy(errors["add"], d),
        "add_s_acc_0.1": pose.add_accuracy(errors["add_s"], d),
        "add_or_add_s_acc_0.1": pose.add_accuracy(errors["add_or_add_s"], d),
    }


def evaluate_pose(
    method: Method, index: PoseIndex, context: int, tasks_per_batch: int, device: str,
    predictions: dict[int, tuple[np.ndarray, np.ndarray]] | None = None,
) -> tuple[dict[str, float], dict[str, dict[str, float]]]:
    """(metrics over the split, metrics per category) of ``method`` on the fixed episodes; with the
    keypoint-offset L1 error (``kp_l1``) where the method's ``predict_with_offset_error`` gives one.
    ``predictions``, where given, receives each task's predicted (R (T, 3, 3), t (T, 3))."""
    scored: list[tuple[int, dict[str, np.ndarray]]] = []
    with torch.no_grad():
        for batch, tasks in eval_pose_batches(index, context, tasks_per_batch):
            pred, l1 = method.predict_with_offset_error(batch.to(device))
            if l1 is not None:
                l1 = l1.cpu().double().numpy()
            pred = pred.cpu().double().numpy()
            R_gt, t_gt = batch.target_R.double().numpy(), batch.target_t.double().numpy()
            for b, task in enumerate(tasks):
                R = pred[b, :, :9].reshape(-1, 3, 3)
                t = pred[b, :, 9:12]
                errors = per_image_errors(index, task, R, t, R_gt[b], t_gt[b])
                if l1 is not None:
                    errors["kp_l1"] = l1[b]
                if predictions is not None:
                    predictions[task] = (R, t)
                scored.append((task, errors))
    return summarise_tasks(index, scored)


def summarise_tasks(
    index: Any, scored: list[tuple[int, dict[str, np.ndarray]]],
    metrics_of: Callable[[dict[str, np.ndarray]], dict[str, float]] | None = None,
) -> tuple[dict[str, float], dict[str, dict[str, float]]]:
    """(metrics over the split, metrics per category) of each task's `per_image_errors`, in the
    order they were scored (a submission is scored by the same function: `benchmarks.submission`).
    ``index``: anything with the tasks' (category, instance) ``task_keys`` (a `PoseIndex`, the
    few-shot kind's index); ``metrics_of`` turns merged errors into metrics (default `summarise`)."""
    metrics_of = metrics_of or summarise
    by_category: dict[str, list[dict[str, np.ndarray]]] = {}
    for task, errors in scored:
        by_category.setdefault(index.task_keys[task][0], []).append(errors)

    def merged(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}

    everything = [p for parts in by_category.values() for p in parts]
    return metrics_of(merged(everything)), {c: metrics_of(merged(p)) for c, p in sorted(by_category.items())}
