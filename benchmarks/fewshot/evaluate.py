"""Scoring few-shot pose predictions: ADD, ADD-S, ADD(-S), ADD-0.1d, ADD-S-0.1d, ADD(-S)-0.1d (the
headline: ADD-S for the symmetric objects), ADD(-S)-0.3d, ADD-0.3d and ADD-S-0.3d through
`benchmarks.metrics.pose`, over a split and per category; the base segmentor's ARI on the query
images (pixels with depth, against the true instance map); the mean latency per query image, in all
and per stage.
"""

from __future__ import annotations

import numpy as np

from baselines.sa6d.batches import STAGES, FewShotPrediction
from benchmarks.fewshot.index import FewShotIndex
from benchmarks.metrics import clustering, pose
from benchmarks.pose.evaluate import summarise_tasks as pose_summarise_tasks

LABELS = {
    "add": "ADD (m)", "add_s": "ADD-S (m)", "add_or_add_s": "ADD(-S) (m)", "add_acc_0.1": "ADD-0.1d",
    "add_s_acc_0.1": "ADD-S-0.1d", "add_or_add_s_acc_0.1": "ADD(-S)-0.1d",
    "add_or_add_s_acc_0.3": "ADD(-S)-0.3d", "add_acc_0.3": "ADD-0.3d", "add_s_acc_0.3": "ADD-S-0.3d",
    "ari": "segmentation ARI", "latency_s": "latency (s)",
    **{f"latency_{s}_s": f"{s} (s)" for s in STAGES},
}


def score_queries(index: FewShotIndex, task: int, rows: np.ndarray, pred: FewShotPrediction
                  ) -> dict[str, np.ndarray]:
    """Per-query errors (metres), diameters, latencies and segmentation ARI of one test object."""
    model = index.model(task)
    R_gt, t_gt = index.R[rows, 0], index.t[rows, 0]  # queries show the object at slot 0
    add = np.atleast_1d(pose.add(pred.R, pred.t, R_gt, t_gt, model.points))
    add_s = np.atleast_1d(pose.add_s(pred.R, pred.t, R_gt, t_gt, model.points))
    out = {"add": add, "add_s": add_s, "add_or_add_s": add_s if model.symmetric else add,
           "diameter": np.full(len(add), model.diameter),
           "latency_s": sum(pred.seconds[s] for s in STAGES),
           **{f"latency_{s}_s": pred.seconds[s] for s in STAGES}}
    if pred.segments is not None:
        aris = []
        for row, segments in zip(rows, pred.segments, strict=True):
            truth = index.decoded(int(row))[2]
            ok = segments >= 0
            score = clustering.ari(truth[ok][None], segments[ok][None]) if ok.sum() > 1 else np.nan
            aris.append(float(score))
        out["ari"] = np.asarray(aris)
    return out


def summarise(errors: dict[str, np.ndarray]) -> dict[str, float]:
    d = errors["diameter"]
    out = {
        "add": float(errors["add"].mean()), "add_s": float(errors["add_s"].mean()),
        "add_or_add_s": float(errors["add_or_add_s"].mean()),
        "add_acc_0.1": pose.add_accuracy(errors["add"], d),
        "add_s_acc_0.1": pose.add_accuracy(errors["add_s"], d),
        "add_or_add_s_acc_0.1": pose.add_accuracy(errors["add_or_add_s"], d),
        "add_or_add_s_acc_0.3": pose.add_accuracy(errors["add_or_add_s"], d, 0.3),
        "add_acc_0.3": pose.add_accuracy(errors["add"], d, 0.3),  # with ADD-S-0.3d, Table 5.2's (FewSOL)
        "add_s_acc_0.3": pose.add_accuracy(errors["add_s"], d, 0.3),
        **{k: float(errors[k].mean()) for k in errors if k.startswith("latency")},
    }
    if "ari" in errors and np.isfinite(errors["ari"]).any():
        out["ari"] = float(np.nanmean(errors["ari"]))
    return out


def summarise_tasks(index: FewShotIndex, scored: list[tuple[int, dict[str, np.ndarray]]]
                    ) -> tuple[dict[str, float], dict[str, dict[str, float]]]:
    """(metrics over the split's query images, metrics per category): the pose kind's grouping with
    this kind's `summarise`."""
    return pose_summarise_tasks(index, scored, summarise)
