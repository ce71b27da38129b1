"""MCMS generation: raster images/s end to end, and the cost of a Cycles frame with mvgen's overhead.

- ``raster``: `make_dataset` of a subset of the ``small`` preset (all 19 training categories, one
  object each (quick: 4 categories), 12 images per object) for the pbr and occlusion variants,
  workers = all cores, everything included (pool start-up, physics, visibility, encoding).
- ``cycles``: images of the ``paper`` preset (640x480, 16 samples, OpenImageDenoise) made one
  scene at a time in this process; the bare Cycles render of each accepted scene is timed apart
  from everything else mvgen does for that image (object building, physics, raster visibility
  checks and camera search, sample assembly), which the issue wants within 10% of the render.
  Renders that were thrown away are counted (target 0: visibility is decided before rendering).
"""

from __future__ import annotations

import tempfile
import time

import numpy as np

from benchmarks.perf import Figure


def _raster(quick: bool) -> list[Figure]:
    from generators.datasets.mcms import MCMS, PBR_TRAIN, MCMSConfig
    from generators.executor import default_workers
    from generators.framework import make_dataset

    workers = default_workers()
    out = []
    for variant in ("pbr", "occlusion"):
        categories = PBR_TRAIN[:4] if quick else PBR_TRAIN
        config = MCMSConfig.preset(
            "small",
            variant=variant,
            train_categories=categories,
            train_objects=1,
            val_objects=0,
            test_objects=0,
            test_cc_objects=0,
            objects_per_shard=1,
        )
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            result = make_dataset(MCMS(), config, tmp, preset="small", workers=workers)
            seconds = time.perf_counter() - start
        rows = result.card.rows
        totals = result.card.splits()["train"].get("totals", {})
        case = (
            f"mcms {variant} raster (small preset subset: {rows} images {config.width}x{config.height}, "
            f"{workers} workers)"
        )
        out += [
            Figure(case, "make_dataset end to end", rows / seconds, "images/s"),
            Figure(case, "camera redraws per image", totals.get("camera_retries", 0) / rows, "draws"),
            Figure(case, "scene rebuilds per image", totals.get("scene_retries", 0) / rows, "scenes"),
        ]
    return out


def _cycles(quick: bool) -> list[Figure]:
    from generators.datasets import mcms

    config = mcms.MCMSConfig.preset("paper", variant="occlusion", views_per_scene=1)
    renders: list[float] = []
    original = mcms._final_render

    def timed(cfg, scene, raster_frame):
        start = time.perf_counter()
        frame = original(cfg, scene, raster_frame)
        renders.append(time.perf_counter() - start)
        return frame

    mcms._final_render = timed
    try:
        rng = np.random.default_rng(0)
        pool = (mcms.MCMS().splits(config)["train"], 0)
        warm = mcms._pbr_images(config, rng, "mug", 0, pool, 1, 0)
        next(warm)  # bpy start-up and first-use compilation, not counted
        renders.clear()
        images = 2 if quick else 4
        keys = [("car", 1), ("chair", 1), ("camera", 1), ("bench", 1)][:images]
        start = time.perf_counter()
        made = 0
        for category, instance in keys:
            for _ in mcms._pbr_images(config, rng, category, instance, pool, 1, 0):
                made += 1
        total = time.perf_counter() - start
    finally:
        mcms._final_render = original
    render = float(np.sum(renders))
    size = f"{config.width}x{config.height}"
    case = f"mcms occlusion cycles (paper preset: {size}, {config.samples} samples, OIDN)"
    return [
        Figure(case, "Cycles render per frame", render / made, "s"),
        Figure(case, "mvgen per frame, all included", total / made, "s"),
        Figure(case, "overhead over the bare render", 100.0 * (total - render) / render, "%", "<= 10 %"),
        Figure(case, "discarded renders", float(len(renders) - made), "renders", "0"),
    ]


def run(quick: bool = False) -> list[Figure]:
    return _raster(quick) + _cycles(quick)
