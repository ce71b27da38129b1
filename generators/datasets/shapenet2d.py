"""ShapeNet2D (thesis, chapter 3): the 2D rotation of an object, on real backgrounds.

The categories and splits of ShapeNet1D (27 training categories of 50 training and 10 held-out
objects, 3 unseen categories of 20), 30 RGB views per object at 64x64 as in the authors' released
data. Azimuth in [0, 180] degrees (to reduce the effect of symmetric ambiguity) and elevation in
[0, 30] degrees relative to a random canonical pose; the label is the unit quaternion of that
rotation, and azimuth and elevation are stored too. The background is a random real photograph
(the library's, or ``--backgrounds DIR``, e.g. SUN2012); the object layer (RGBA) is stored as well,
so that a loader can composite new backgrounds on the fly (domain randomisation).

Conventions and choices the thesis leaves open:

- The canonical pose of an object is a random azimuth, seen from the horizon (elevation 0). A view
  turns the object by ``azimuth`` about its up axis and raises the camera by ``elevation``.
- The label is the camera-frame rotation from the canonical view to this view,
  ``R_rel = R @ canonical_R.T`` (independent of the canonical azimuth), as a quaternion
  (w, x, y, z) with w >= 0.
- ``object_rgba`` has straight (not premultiplied) colour; ``image`` is exactly
  ``rgba.rgb * a + background * (1 - a)`` up to rounding.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from generators.compositing import BLACK, composite, coverage
from generators.datasets import turntable
from generators.datasets.shapenet1d import (
    PoseSplitsConfig,
    check_pose_config,
    draw_angle,
    pose_dirname,
    pose_plan,
    pose_rows,
)
from generators.errors import UsageError
from generators.features import Array, Image, Value
from generators.recipe import Recipe, Sample, ShardSpec
from generators.rotations import quaternion


@dataclass(frozen=True)
class ShapeNet2DConfig(PoseSplitsConfig):
    views: int = field(default=30, metadata={"help": "images per object", "min": 1})
    size: int = field(default=64, metadata={"help": "image side in pixels (RGB)", "min": 16})
    azimuth_range_deg: tuple[float, ...] = field(default=(0.0, 180.0), metadata={
        "help": "azimuth range relative to the canonical pose, degrees", "length": 2,
        "min": -360.0, "max": 360.0})
    elevation_range_deg: tuple[float, ...] = field(default=(0.0, 30.0), metadata={
        "help": "elevation range relative to the canonical pose, degrees", "length": 2,
        "min": 0.0, "below": 90.0})
    backgrounds: str | None = field(default=None, metadata={
        "help": "a folder of background photographs (e.g. SUN2012) instead of the library's"})

    PRESETS = {
        "tiny": {"train_categories": ("car", "chair"), "test_categories": ("bus",),
                 "objects_per_category": 4, "held_out_objects": 2, "test_cc_objects": 2, "views": 3},
        "small": {},
        "paper": {"objects_per_category": 60, "held_out_objects": 10, "test_cc_objects": 20},
    }

    def __post_init__(self) -> None:
        check_pose_config(self)
        for name, bounds in (("azimuth", self.azimuth_range_deg), ("elevation", self.elevation_range_deg)):
            if not bounds[0] <= bounds[1]:
                raise UsageError(f"--{name}-range-deg takes LOW HIGH with LOW <= HIGH, got {bounds}")


class ShapeNet2D(Recipe):
    name = "shapenet2d"
    version = "1.0.0"
    description = "Azimuth and elevation (a quaternion) relative to a canonical pose, on photos (RGB 64x64)"
    Config = ShapeNet2DConfig

    def features(self, config: ShapeNet2DConfig):
        return {
            "image": Image(3),
            "quaternion": Array("float64", (4,)),  # the label: (w, x, y, z) of R @ canonical_R.T
            "azimuth": Value("float64"), "elevation": Value("float64"),  # radians, relative
            "object_rgba": Image(4),
            "category": Value("string"), "object": Value("int64"), "view": Value("int64"),
            "R": Array("float64", (3, 3)), "t": Array("float64", (3,)), "K": Array("float64", (3, 3)),
            "canonical_R": Array("float64", (3, 3)),
        }

    def dirname(self, config: ShapeNet2DConfig, preset: str) -> str:
        return pose_dirname(self.name, config, preset)

    def num_rows(self, config: ShapeNet2DConfig) -> int:
        return pose_rows(config)

    def plan(self, config: ShapeNet2DConfig) -> list[ShardSpec]:
        if config.backgrounds is not None and not Path(config.backgrounds).is_dir():
            raise UsageError(f"--backgrounds {config.backgrounds}: no such folder")
        return pose_plan(config)

    def make_shard(self, config: ShapeNet2DConfig, spec: ShardSpec, rng: np.random.Generator
                   ) -> Iterator[Sample]:
        from assets.procedural.backgrounds import real_background

        azimuths, elevations = np.radians(config.azimuth_range_deg), np.radians(config.elevation_range_deg)

        def angles(r: np.random.Generator) -> tuple[float, float]:
            return r.uniform(*azimuths), r.uniform(*elevations)

        views = turntable.orbit(spec.payload, config, rng, angles, background=BLACK)
        for v, obj_rng in views:
            background = real_background(obj_rng, config.size, config.backgrounds)
            image, rgba = composite(v.frame.rgb, coverage(v.frame), background)
            yield {"image": image, "quaternion": quaternion(v.R @ v.canonical_R.T),
                   "azimuth": v.azimuth, "elevation": v.elevation, "object_rgba": rgba,
                   "category": v.category, "object": v.instance, "view": v.index,
                   "R": v.R, "t": v.t, "K": v.K, "canonical_R": v.canonical_R}

    def label_conventions(self, config: ShapeNet2DConfig) -> dict[str, dict]:
        """The label's frame: camera-frame axes that a change of elevation and of azimuth turn
        about. The label is R(a, e) = C(e) rot_z(a) C(0)^T, C(e) the camera's rotation at elevation
        e, and C(e) = C(0) rot_y(e), so R(a + da, e + de) = A(de) R(a, e) B(da): A turns by de about
        C(0) y (the elevation axis), B by da about C(0) z (the azimuth axis)."""
        c0 = turntable.camera(config.size, turntable.DISTANCE, 0.0).world_to_camera[:3, :3]
        elevation, azimuth = c0 @ np.array([0.0, 1.0, 0.0]), c0 @ np.array([0.0, 0.0, 1.0])
        return {"quaternion": {"order": "wxyz", "elevation_axis": [float(x) for x in elevation],
                               "azimuth_axis": [float(x) for x in azimuth]}}

    def caption(self, row: Sample) -> str:
        if "azimuth" not in row:
            return str(row.get("category", ""))
        return (f"{row.get('category', '')} az{np.degrees(row['azimuth']):.0f} "
                f"el{np.degrees(row['elevation']):.0f}")

    def annotate(self, image: np.ndarray, row: Sample) -> np.ndarray:
        return draw_angle(image, row["azimuth"], (255, 40, 40)) if "azimuth" in row else image
