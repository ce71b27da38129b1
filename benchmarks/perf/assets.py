"""Build time of procedural objects: `make_object` alone, and with what datasets also need.

For every category in `assets.procedural.CATEGORIES`, instances 0..n-1 (n = 50, quick: 5) are
built once each after one untimed warm-up build (which imports the builder module). "build" is
`make_object`; "build + measures" also computes the keypoints, the diameter and the collision
hulls, as a dataset recipe does. The issue's target is a 20 ms median per instance.
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.perf import Figure

TARGET = "< 20 ms median"


def _time_ms(category: str, instance: int, measures: bool) -> float:
    from assets.procedural import make_object

    start = time.perf_counter()
    asset = make_object(category, instance, seed=0)
    if measures:
        asset.keypoints, asset.diameter, asset.collision_hulls  # noqa: B018 (computed and cached)
    return 1000.0 * (time.perf_counter() - start)


def run(quick: bool = False) -> list[Figure]:
    from assets.procedural import CATEGORIES

    n = 5 if quick else 50
    case = f"assets ({n} instances per category)"
    figures, builds, fulls = [], [], []
    for category in CATEGORIES:
        _time_ms(category, n, measures=True)  # warm-up: module import, first-use caches
        build = np.array([_time_ms(category, i, measures=False) for i in range(n)])
        full = np.array([_time_ms(category, i, measures=True) for i in range(n)])
        builds.append(build)
        fulls.append(full)
        figures += [
            Figure(case, f"{category}: build median", float(np.median(build)), "ms", TARGET),
            Figure(case, f"{category}: build p90", float(np.percentile(build, 90)), "ms"),
            Figure(case, f"{category}: build + measures median", float(np.median(full)), "ms", TARGET),
        ]
    build, full = np.concatenate(builds), np.concatenate(fulls)
    worst = max(range(len(CATEGORIES)), key=lambda i: np.median(fulls[i]))
    return figures + [
        Figure(case, "all categories: build median", float(np.median(build)), "ms", TARGET),
        Figure(case, "all categories: build p90", float(np.percentile(build, 90)), "ms"),
        Figure(case, "all categories: build + measures median", float(np.median(full)), "ms", TARGET),
        Figure(case, "all categories: build + measures p90", float(np.percentile(full, 90)), "ms"),
        Figure(
            case,
            f"slowest category ({CATEGORIES[worst]}): build + measures median",
            float(np.median(fulls[worst])),
            "ms",
            TARGET,
        ),
    ]
