"""Renderers of a `generators.scene.Scene`: ``raster`` (pyrender, milliseconds) and ``cycles``
(Blender, physically based). Both return a `generators.scene.Frame`."""

from __future__ import annotations

from typing import TYPE_CHECKING

from generators.errors import UsageError

if TYPE_CHECKING:
    from generators.scene import Frame, Scene

RENDERERS = ("raster", "cycles")
CYCLES_MAX_SAMPLES = 1 << 24  # the most samples per pixel Blender's Cycles takes (its property's hard max)


def render(scene: Scene, renderer: str = "raster", **options) -> Frame:
    if renderer == "raster":
        from generators.render.raster import render as raster_render

        return raster_render(scene, **options)
    if renderer == "cycles":
        from generators.render.cycles import render as cycles_render

        return cycles_render(scene, **options)
    raise UsageError(f"unknown renderer {renderer!r} (choose from: {', '.join(RENDERERS)})")
