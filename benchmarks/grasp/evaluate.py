"""The grasp error rate (thesis Eq. 7.3) of a method on a split, against the context size K.

Every K is scored on the same targets of the same fixed draws (`episodes.eval_batches`); a method
scores all sizes of a batch at once (`Method.predict_context_sizes`: ConDex encodes every grasp
once). The rate at K is over every target grasp of every object of the split.
"""

from __future__ import annotations

import numpy as np
import torch

from baselines.api import Method
from benchmarks.grasp.episodes import GraspIndex, eval_batches
from benchmarks.metrics.grasping import grasp_error_rate


def error_rates(method: Method, index: GraspIndex, sizes: list[int], largest: int, tasks_per_batch: int,
                device: str) -> list[float]:
    """The grasp error rate at each K of ``sizes`` (each at most ``largest``)."""
    scores, truth = predict_scores(method, index, sizes, largest, tasks_per_batch, device)
    return [grasp_error_rate(scores[k], truth) for k in sizes]


def predict_scores(method: Method, index: GraspIndex, sizes: list[int], largest: int, tasks_per_batch: int,
                   device: str) -> tuple[dict[int, np.ndarray], np.ndarray]:
    """(K -> the method's score of every target grasp, the outcomes), each (objects x targets,) in the
    order of `episodes.eval_rows`: object by object, its targets in drawn order."""
    scores: dict[int, list[np.ndarray]] = {k: [] for k in sizes}
    outcomes: list[np.ndarray] = []
    with torch.no_grad():
        for batch in eval_batches(index, largest, tasks_per_batch):
            batch = batch.to(device)
            for k, q in zip(sizes, method.predict_context_sizes(batch, sizes), strict=True):
                scores[k].append(q.reshape(-1).cpu().numpy())
            outcomes.append(batch.target_y.reshape(-1).cpu().numpy())
    return {k: np.concatenate(scores[k]) for k in sizes}, np.concatenate(outcomes)
