"""The chapter-3 analyses of a trained method on the test splits, stored in its result record.

- `context_curve`: the headline metric against the context size K = 1, ..., 25, beyond the 15 of
  training (thesis Fig. 3.2a-b). Each task has one fixed draw of contexts and targets; the context of
  size K is the first K of it, so every K is scored on the same targets (`episodes.curve_batches`);
  `Method.predict_context_sizes` (CNP and MAML adapting its head override it) encodes each image once.
  Sizes a split's smallest task cannot hold with one target left are dropped (the tiny presets
  stop at K = 1 or 2).
- `cluster_tasks`: k-means on the task representations (`CNP.task_representation`) of every test
  task (test_ic and test_cc together: novel objects of every category, as in Table 3.11), with k
  the number of categories. ARI and mutual information compare the clusters with the categories;
  the silhouette, Calinski-Harabasz and Davies-Bouldin indices describe the k-means clustering
  itself (how compact and apart its clusters are: "a more dispersed latent distribution" scores
  lower), on the raw representations. Each task's context is the one of the evaluation episodes.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from baselines.api import Method
from benchmarks.metrics import HIGHER_IS_BETTER, METRICS
from benchmarks.registry import BenchmarkDataset
from benchmarks.regression.episodes import curve_batches, eval_batches
from benchmarks.task_index import TaskIndex

CONTEXT_SIZES = tuple(range(1, 26))
CLUSTER_SCORES = {"cluster_ari": "ARI", "mutual_info": "MI", "silhouette": "SS",
                  "calinski_harabasz": "CHI", "davies_bouldin": "DBI"}  # metric -> label, Table 3.11
KMEANS_RESTARTS = 10


def _headline(bench: BenchmarkDataset, pred: list[np.ndarray], target: list[np.ndarray]) -> float:
    value = METRICS.get(bench.headline)(np.concatenate(pred), np.concatenate(target))
    return float(np.asarray(value, np.float64).mean())


def context_curve(method: Method, bench: BenchmarkDataset, indexes: dict[str, TaskIndex],
                  device: str) -> dict[str, Any] | None:
    """``{"metric": headline, "x": [K...], "splits": {split: [value per K]}}``, or None without splits;
    each value over the targets of the benchmark's ``eval_draws`` draws of every task, as the tests."""
    if not indexes:
        return None
    largest = min(index.max_context(max(CONTEXT_SIZES)) for index in indexes.values())
    sizes = [k for k in CONTEXT_SIZES if k <= largest]
    values = {}
    with torch.no_grad():
        for split, index in indexes.items():
            preds: dict[int, list[np.ndarray]] = {k: [] for k in sizes}
            targets: dict[int, list[np.ndarray]] = {k: [] for k in sizes}
            for batch in curve_batches(index, max(sizes), bench.targets, bench.tasks_per_batch,
                                       bench.eval_draws):
                batch = batch.to(device)
                dim = batch.target_y.shape[-1]
                for k, pred in zip(sizes, method.predict_context_sizes(batch, sizes), strict=True):
                    preds[k].append(pred.reshape(-1, dim).cpu().numpy())
                    targets[k].append(batch.target_y.reshape(-1, dim).cpu().numpy())
            values[split] = [_headline(bench, preds[k], targets[k]) for k in sizes]
    return {"metric": bench.headline, "x": sizes, "splits": values}


def cluster_tasks(method: Method, bench: BenchmarkDataset, indexes: dict[str, TaskIndex],
                  device: str) -> dict[str, Any] | None:
    """``{"splits", "tasks", "categories", "scores"}``, or None where the method has no task
    representation, the tasks carry no category, or there are too few tasks for k categories."""
    if "category" not in bench.task_key or not indexes:
        return None
    where = bench.task_key.index("category")
    features, categories = [], []
    for index in indexes.values():
        for batch in eval_batches(index, bench.eval_context, 1, bench.tasks_per_batch):
            represented = method.task_representation(batch.to(device))
            if represented is None:  # the method has none
                return None
            features.append(represented.cpu().numpy().astype(np.float64))
        categories += [key[where] for key in index.task_keys]
    x = np.concatenate(features)
    truth = np.unique(np.asarray(categories), return_inverse=True)[1]
    k = int(truth.max()) + 1
    if k < 2 or len(x) <= k:
        return None
    from sklearn.cluster import KMeans

    clusters = KMeans(n_clusters=k, n_init=KMEANS_RESTARTS, random_state=0).fit_predict(x)
    if len(np.unique(clusters)) < 2:  # identical representations: the indices are undefined
        return None
    scores = {name: float(METRICS.get(name)(truth, clusters)) for name in ("cluster_ari", "mutual_info")}
    scores |= {name: float(METRICS.get(name)(x, clusters))
               for name in ("silhouette", "calinski_harabasz", "davies_bouldin")}
    return {"splits": list(indexes), "tasks": len(x), "categories": k, "scores": scores}


def cluster_metric_info() -> dict[str, dict[str, Any]]:
    return {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": label}
            for m, label in CLUSTER_SCORES.items()}
