"""Dataset generation end to end: ``make_dataset`` of Distractor (render, encode, write) in images/s.

A subset of the ``small`` preset (the issue's target case): the same categories, views, image size
and raster backend, with fewer objects per category (10, quick: 2) in shards of 10 objects so that
every worker stays busy; workers = all cores. Pool start-up, imports and GL contexts are included,
as they are in ``mvgen make``. The issue's target is 300 images/s on 2 cores.
"""

from __future__ import annotations

import tempfile
import time

from benchmarks.perf import Figure

TARGET = ">= 300 images/s"


def run(quick: bool = False) -> list[Figure]:
    from generators.datasets.distractor import Distractor, DistractorConfig
    from generators.executor import default_workers
    from generators.framework import make_dataset

    per_category = 2 if quick else 10
    config = DistractorConfig.preset("small", objects_per_category=per_category, objects_per_shard=10)
    workers = default_workers()
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = make_dataset(Distractor(), config, tmp, preset="small", workers=workers)
        seconds = time.perf_counter() - start
    rows = result.card.rows
    case = (f"generate distractor (small preset, {per_category} objects per category: {rows} images "
            f"{config.size}x{config.size}, raster, {workers} workers)")
    return [
        Figure(case, "make_dataset end to end", rows / seconds, "images/s", TARGET),
        Figure(case, "per image per worker", 1000.0 * seconds * workers / rows, "ms"),
    ]
