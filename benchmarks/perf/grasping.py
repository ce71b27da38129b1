"""Grasp trials per second: Letters in pybullet and Bottles in mujoco, the whole recipe pipeline.

A trial's share of the per-object work is included (building the object, loading it in the
simulator, the depth image, sampling candidates, the crops), as `mvgen make` does it; shard
writing is not. "1 process" runs one shard; "2 processes" runs two shards at once in a spawn pool,
one per core, as `mvgen make --workers 2` does. One untimed object comes first (imports).
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

from benchmarks.perf import Figure

TARGET = ">= 50 trials/s on 2 cores"


def _shard(args: tuple[str, int, int, int]) -> tuple[int, float]:
    """Make one shard of ``objects`` objects of ``trials`` trials; (trials, seconds)."""
    from generators.datasets import RECIPES
    from generators.recipe import ShardSpec, shard_rng

    name, objects, trials, index = args
    recipe = RECIPES.get(name)()
    config = recipe.Config.preset("small", trials=trials)
    cats = config.train_categories
    payload = tuple((cats[k % len(cats)], 1000 * index + k) for k in range(objects))
    warm = ShardSpec("train", trials, payload[:1], index=index)
    list(recipe.make_shard(config, warm, shard_rng(1, index)))
    spec = ShardSpec("train", objects * trials, payload, index=index)
    start = time.perf_counter()
    n = sum(1 for _ in recipe.make_shard(config, spec, shard_rng(0, index)))
    return n, time.perf_counter() - start


def run(quick: bool = False) -> list[Figure]:
    objects, trials = (2, 30) if quick else (8, 30)
    figures = []
    for name, engine in (("letters", "pybullet"), ("bottles", "mujoco")):
        case = f"grasping ({name}, {engine}, {objects} objects x {trials} trials per process)"
        n, seconds = _shard((name, objects, trials, 0))
        figures.append(Figure(case, "1 process", n / seconds, "trials/s"))
        with ProcessPoolExecutor(2, mp_context=get_context("spawn")) as pool:
            done = list(pool.map(_shard, [(name, objects, trials, 1), (name, objects, trials, 2)]))
        # Each worker times its own shard after its warm-up; the slower one bounds the pair.
        rate = sum(n for n, _ in done) / max(s for _, s in done)
        figures.append(Figure(case, "2 processes", rate, "trials/s", TARGET))
    return figures
