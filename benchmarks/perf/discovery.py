"""Object-discovery datasets end to end: ``make_dataset`` of dsprites, clevr and chairs in images/s.

Each recipe at its ``small`` preset with fewer images (quick: fewer still), raster backend, in
shards small enough to keep every worker busy; workers = all cores. Pool start-up, imports and GL
contexts are included, as they are in ``mvgen make``. One more figure: seconds per CLEVR image
on the paper preset's renderer (Cycles, its samples, denoised) on the device Cycles picks, from
a scene the raster backend has placed.
"""

from __future__ import annotations

import tempfile
import time

from benchmarks.perf import Figure


def _make(recipe, config, workers: int) -> tuple[int, float]:
    from generators.framework import make_dataset

    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = make_dataset(recipe, config, tmp, preset="small", workers=workers)
        return result.card.rows, time.perf_counter() - start


def _cycles_seconds(images: int) -> tuple[float, str, int]:
    import numpy as np

    from generators.datasets.clevr import ClevrConfig, draw_scene
    from generators.render import cycles, render

    config = ClevrConfig.preset("paper")
    rng = np.random.default_rng(0)
    scenes = [draw_scene(config, rng)[0] for _ in range(images + 1)]
    render(scenes[0], "cycles", samples=config.samples, denoise=True)  # Blender's set-up, untimed
    start = time.perf_counter()
    for scene in scenes[1:]:
        render(scene, "cycles", samples=config.samples, denoise=True)
    return (time.perf_counter() - start) / images, cycles.resolve_device("auto"), config.samples


def run(quick: bool = False) -> list[Figure]:
    from generators.datasets.chairs import Chairs, ChairsConfig
    from generators.datasets.clevr import Clevr, ClevrConfig
    from generators.datasets.dsprites import DSprites, DSpritesConfig
    from generators.executor import default_workers

    workers = default_workers()
    cases = [
        ("dsprites", DSprites(), DSpritesConfig.preset(
            "small", train_images=400 if quick else 4000, eval_images=0, val_images=0,
            images_per_shard=100 if quick else 500)),
        ("clevr6", Clevr(), ClevrConfig.preset(
            "small", train_images=20 if quick else 200, eval_images=0, val_images=0,
            images_per_shard=10 if quick else 25)),
        ("clevr10", Clevr(), ClevrConfig.preset(
            "small", max_objects=10, train_images=20 if quick else 200, eval_images=0, val_images=0,
            images_per_shard=10 if quick else 25)),
        ("chairs", Chairs(), ChairsConfig.preset(
            "small", train_scenes=4 if quick else 40, eval_scenes=0, val_scenes=0,
            scenes_per_shard=2 if quick else 5)),
    ]
    figures = []
    for name, recipe, config in cases:
        rows, seconds = _make(recipe, config, workers)
        case = f"discovery {name} (small preset, {rows} images, raster where rendered, {workers} workers)"
        figures += [Figure(case, "make_dataset end to end", rows / seconds, "images/s"),
                    Figure(case, "per image per worker", 1000.0 * seconds * workers / rows, "ms")]
    seconds, device, samples = _cycles_seconds(1 if quick else 3)
    case = f"discovery clevr paper renderer (Cycles {samples} spp, denoised, 128x128, {device})"
    figures.append(Figure(case, "render one image", seconds, "s"))
    return figures
