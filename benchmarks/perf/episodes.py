"""Episode loading: images decoded into batches per second, against Hugging Face `datasets`.

Both sides load the same rows of the same shards (a Distractor set: 128x128 grey PNG) into float32
arrays of shape (B, K+T, 1, H, W): ours through `TaskIndex` + `TrainEpisodes`, the Hugging Face side
by loading the shards with ``datasets.load_dataset("parquet", ...)`` (its Arrow cache build
included, as a user would pay it) and indexing them with the row numbers our sampler picked.
"""

from __future__ import annotations

import tempfile
import time

import numpy as np

from benchmarks.perf import Figure


def run(quick: bool = False) -> list[Figure]:
    import datasets

    from benchmarks.regression.episodes import TrainEpisodes
    from benchmarks.task_index import TaskIndex
    from generators.dataset import open_dataset
    from generators.datasets.distractor import Distractor, DistractorConfig
    from generators.framework import make_dataset

    steps = 10 if quick else 40
    config = DistractorConfig.preset("tiny", size=128, objects_per_category=10, views=30,
                                     objects_per_shard=10)
    with tempfile.TemporaryDirectory() as tmp:
        make_dataset(Distractor(), config, f"{tmp}/toy", preset="tiny")
        ds = open_dataset(f"{tmp}/toy")

        def ours(cache_bytes: int) -> tuple[float, int, TrainEpisodes]:
            start = time.perf_counter()
            index = TaskIndex(ds, "train", ["image"], "centre", cache_bytes=cache_bytes)
            episodes = TrainEpisodes(
                index, seed=0, steps=steps, tasks_per_batch=8, context_range=(5, 15), targets=15
            )
            n = sum(
                int(np.prod(b.context_x.shape[:2]) + np.prod(b.target_x.shape[:2]))
                for b in (episodes[i] for i in range(steps))
            )
            return time.perf_counter() - start, n, episodes

        cold, _, _ = ours(0)
        warm, ours_images, episodes = ours(2 * 2**30)

        picks = [episodes.rows(step)[0] for step in range(steps)]
        files = [f"{tmp}/toy/{s.file}" for s in ds.card.shards if s.split == "train"]
        start = time.perf_counter()
        hf = datasets.load_dataset(
            "parquet", data_files={"train": files}, split="train", cache_dir=f"{tmp}/hf-cache"
        )
        hf_images = 0
        for rows in picks:
            images = hf[rows.ravel().tolist()]["image"]
            batch = np.stack([np.asarray(img, np.float32) / 255.0 for img in images])
            batch = batch.reshape(*rows.shape, 1, 128, 128)
            hf_images += rows.size
        theirs = time.perf_counter() - start
    case = f"episodes ({steps} batches of 8 tasks, K 5-15 + 15 targets, 128x128 grey)"
    ours_rate, hf_rate = ours_images / warm, hf_images / theirs
    return [
        Figure(case, "mvsuite TaskIndex + TrainEpisodes (decode cache)", ours_rate, "images/s"),
        Figure(case, "mvsuite, decode cache off", ours_images / cold, "images/s"),
        Figure(case, "Hugging Face datasets, same rows", hf_rate, "images/s"),
        Figure(case, "speed-up", ours_rate / hf_rate, "x", ">= 2x"),
    ]
