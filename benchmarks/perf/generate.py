"""Dataset generation end to end: ``make_dataset`` of Distractor (render, encode, write) in images/s.

The issue's target case: the whole ``small`` preset, as ``mvgen make distractor --preset small``
makes it (43,200 images; quick: 2 objects per category in shards of 10 objects), workers = all
cores. Pool start-up, imports, GL contexts and the object library are included, as they are in
``mvgen make``. The issue's target is 300 images/s on 2 cores.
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

    config = (DistractorConfig.preset("small", objects_per_category=2, objects_per_shard=10) if quick
              else DistractorConfig.preset("small"))
    workers = default_workers()
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = make_dataset(Distractor(), config, tmp, preset="small", workers=workers)
        seconds = time.perf_counter() - start
    rows = result.card.rows
    case = (f"mvgen make distractor (small preset, {config.objects_per_category} objects per category: "
            f"{rows} images {config.size}x{config.size}, raster, {workers} workers)")
    return [
        Figure(case, "make_dataset end to end", rows / seconds, "images/s", TARGET),
        Figure(case, "per image per worker", 1000.0 * seconds * workers / rows, "ms"),
    ]
