"""Frames per second of each renderer on a typical scene, at 128x128 and 640x480.

The scene is three procedural objects at their real sizes about 1 m from the camera (a mug, a
bottle and a camera, as in tests/generators/test_render_cycles.py) under one directional light on
a flat background; each frame turns the objects to a new azimuth, as a dataset's views do, so
meshes are reused but poses change. "raster" is the pyrender backend producing colour, depth and
the instance map (two passes); "cycles" is the Blender backend at 16 samples per pixel, without
denoising, on the device it picks by default ("auto": a GPU if there is one, else the CPU; the
figure's name says which). One untimed frame per backend and size comes first (imports, the EGL
context, Blender's scene set-up and the asset caches).
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.perf import Figure

SIZES = ((128, 128), (640, 480))
CYCLES_SAMPLES = 16
_PLACES = (("mug", (-0.07, -0.12, -0.05)), ("bottle", (0.0, 0.05, 0.0)), ("camera", (0.17, -0.02, -0.04)))


def _scenes(width: int, height: int, count: int) -> list:
    from assets.procedural import make_object
    from assets.procedural.primitives import rotation
    from generators.scene import Camera, Light, Scene, SceneObject, intrinsics, look_at, rigid

    assets = [make_object(category, 0, seed=0) for category, _ in _PLACES]
    camera = Camera(intrinsics(width, height, np.radians(30)), width, height,
                    look_at(np.array([0.1, -0.95, 0.35]), np.array([0.03, 0.0, 0.0])))
    light = Light("directional", np.array([0.5, -1.0, 2.0]))
    scenes = []
    for k in range(count):
        yaw = 2.0 * np.pi * k / count
        objects = [SceneObject(asset, rigid(rotation(yaw + i, "z"), np.array(t)), i + 1)
                   for i, (asset, (_, t)) in enumerate(zip(assets, _PLACES, strict=True))]
        scenes.append(Scene(camera, objects, [light], background=(0.3, 0.3, 0.35)))
    return scenes


def _fps(render, scenes: list) -> float:
    render(scenes[0])  # warm-up
    start = time.perf_counter()
    for scene in scenes:
        render(scene)
    return len(scenes) / (time.perf_counter() - start)


def run(quick: bool = False) -> list[Figure]:
    from generators.render import cycles, raster

    device = cycles.resolve_device("auto")
    frames = {"raster": 20 if quick else 200, "cycles": 2 if quick else 10}
    case = "render"
    figures = []
    for width, height in SIZES:
        size = f"{width}x{height}"
        raster_fps = _fps(raster.render, _scenes(width, height, frames["raster"]))
        cycles_fps = _fps(lambda s: cycles.render(s, samples=CYCLES_SAMPLES),
                          _scenes(width, height, frames["cycles"]))
        figures += [
            Figure(case, f"raster {size}, colour + depth + instance ({frames['raster']} frames)",
                   raster_fps, "frames/s"),
            Figure(case, f"cycles {size}, {CYCLES_SAMPLES} samples, {device} ({frames['cycles']} frames)",
                   cycles_fps, "frames/s"),
        ]
    return figures
