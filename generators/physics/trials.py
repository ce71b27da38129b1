"""A grasp dataset recipe over simulated objects, shared by Letters (pybullet) and Bottles (mujoco).

Per object: a random resting pose on the table (within 2 cm of the centre, any yaw), one overhead
depth image, ``trials`` antipodal candidates drawn from it, each executed from the same settled
scene. Each row is one trial: the GQ-CNN crop, grasp depth, label, grasp in the image and the
world, the trial's lift, slip and rotation, and the object's physical parameters.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import ClassVar

import cv2
import numpy as np

from generators.errors import UsageError
from generators.features import Array, FloatMap, Image, Value
from generators.physics.grasping import CROP, WINDOW, crop, grey, sample_grasps
from generators.recipe import Recipe, RecipeConfig, Sample, ShardSpec
from generators.rotations import rot_z
from generators.splits import chunks, fraction_splits

PLACEMENT = 0.02  # metres: the object's origin within this of the table centre, each axis


@dataclass(frozen=True)
class GraspConfig(RecipeConfig):
    train_categories: tuple[str, ...] = ()
    test_categories: tuple[str, ...] = ()
    objects_per_category: int = field(default=20, metadata={"help": "objects per category", "min": 1})
    held_out: float = field(default=0.05, metadata={
        "help": "fraction of each training category's objects held out (half val_ic, half test_ic)",
        "min": 0.0, "below": 1.0})
    trials: int = field(default=30, metadata={"help": "grasp trials per object", "min": 1})
    homogeneous: bool = field(default=False, metadata={
        "help": "uniform density and friction (a conventional DexNet's data)"})
    finger_force: float = field(default=15.0, metadata={"help": "gripper force per finger, newtons",
                                                        "above": 0.0, "max": 200.0})
    asset_seed: int = field(default=0, metadata={"help": "seed of the objects"})
    objects_per_shard: int = field(default=10, metadata={"help": "objects per shard", "min": 1})

    CATEGORIES: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        known = set(self.CATEGORIES)
        for name in (*self.train_categories, *self.test_categories):
            if name not in known:
                raise UsageError(f"unknown category {name!r} (choose from: {', '.join(self.CATEGORIES)})")
        if set(self.train_categories) & set(self.test_categories):
            raise UsageError("a category cannot be both a training and a test category")
        if not self.train_categories:
            raise UsageError("--train-categories must name at least one category")


class GraspRecipe(Recipe):
    """Subclasses set ``make_object(category, instance, seed, homogeneous)`` and ``simulator``."""

    def make_object(self, category: str, instance: int, seed: int, homogeneous: bool):
        raise NotImplementedError

    def simulator(self, obj, pose: tuple[float, float, float], finger_force: float):
        raise NotImplementedError

    def dirname(self, config: GraspConfig, preset: str) -> str:
        """``<name>-<preset>``, ``<name>-homogeneous-<preset>`` for the homogeneous twin, so that the
        two variants of one preset never share a folder."""
        return "-".join([self.name, *(["homogeneous"] if config.homogeneous else []), preset])

    def info(self, dataset) -> list[str]:
        lines = ["", "grasp positive rate per category (all trials; per object: mean ± std, range)"]
        for cat, r in positive_rates(dataset).items():
            lines.append(f"  {cat:<10} {100 * r['positive_rate']:5.1f} %   objects {r['objects']:>4}: "
                         f"{100 * r['object_rate_mean']:5.1f} ± {100 * r['object_rate_std']:4.1f} %, "
                         f"{100 * r['object_rate_min']:.0f}-{100 * r['object_rate_max']:.0f} %")
        return lines

    def features(self, config: GraspConfig):
        return {
            "image": Image(1),  # the crop as height above the table, 0-8 cm in 0-255 (previews)
            "depth": FloatMap(),  # the 32x32 crop, camera z in metres (the GQ-CNN input)
            "grasp_depth": Value("float64"),  # fingertip depth z, camera frame, metres
            "success": Value("bool"),  # the label
            "grasp_uv": Array("float64", (2,)), "grasp_angle": Value("float64"),
            "grasp_width": Value("float64"),
            "grasp_position": Array("float64", (3,)), "grasp_yaw": Value("float64"),
            "K": Array("float64", (3, 3)), "camera_to_world": Array("float64", (4, 4)),
            "table_depth": Value("float64"),
            "lift_height": Value("float64"), "slip": Value("float64"), "rotation": Value("float64"),
            "category": Value("string"), "object": Value("int64"), "trial": Value("int64"),
            "object_pose": Array("float64", (3,)),  # x, y, yaw on the table
            "object_mass": Value("float64"), "object_com": Array("float64", (3,)),  # world frame
            "physics": Value("string"),  # JSON: per part mass, friction, geometry (analysis only)
        }

    def splits(self, config: GraspConfig) -> dict[str, list[tuple[str, int]]]:
        return fraction_splits(config.train_categories, config.test_categories,
                               config.objects_per_category, config.held_out)

    def num_rows(self, config: GraspConfig) -> int:
        categories = len(config.train_categories) + len(config.test_categories)
        return categories * config.objects_per_category * config.trials

    def image_size(self, config: GraspConfig) -> tuple[int, int]:
        return CROP, CROP

    def plan(self, config: GraspConfig) -> list[ShardSpec]:
        return [ShardSpec(split, len(group) * config.trials, group)
                for split, objects in self.splits(config).items()
                for group in chunks(objects, config.objects_per_shard)]

    def make_shard(self, config: GraspConfig, spec: ShardSpec, rng: np.random.Generator
                   ) -> Iterator[Sample]:
        for (category, instance), obj_rng in zip(spec.payload, rng.spawn(len(spec.payload)), strict=True):
            obj = self.make_object(category, instance, config.asset_seed, config.homogeneous)
            pose = (*obj_rng.uniform(-PLACEMENT, PLACEMENT, 2), float(obj_rng.uniform(0, 2 * np.pi)))
            sim = self.simulator(obj, pose, config.finger_force)
            try:
                yield from self._trials(config, obj, sim, pose, category, instance, obj_rng)
            finally:
                sim.close()

    def _trials(self, config, obj, sim, pose, category, instance, rng) -> Iterator[Sample]:
        depth = sim.depth()
        grasps = sample_grasps(depth, sim.camera, config.trials, rng)
        if not grasps:
            raise RuntimeError(f"no antipodal grasp found on {category} {instance}")
        # Rarely fewer candidates than trials exist: the missing trials repeat drawn candidates.
        grasps += [grasps[int(k)] for k in rng.integers(len(grasps), size=config.trials - len(grasps))]
        table = float(np.median(depth[[0, -1]]))
        physics = obj.physics()
        com = rot_z(pose[2]) @ np.asarray(physics["com"]) + [*pose[:2], 0]
        text = json.dumps(physics)
        cam = sim.camera
        for trial, grasp in enumerate(grasps):
            result = sim.execute(grasp)
            window = crop(depth, grasp)
            yield {
                "image": grey(window, table), "depth": window, "grasp_depth": grasp.depth,
                "success": result.success, "grasp_uv": (grasp.u, grasp.v), "grasp_angle": grasp.angle,
                "grasp_width": grasp.width, "grasp_position": grasp.position(cam), "grasp_yaw": grasp.yaw,
                "K": cam.K, "camera_to_world": cam.camera_to_world, "table_depth": table,
                "lift_height": result.lift_height, "slip": result.slip, "rotation": result.rotation,
                "category": category, "object": instance, "trial": trial, "object_pose": pose,
                "object_mass": physics["total_mass"], "object_com": com, "physics": text,
            }

    def caption(self, row: Sample) -> str:
        label = {True: "ok", False: "fail"}.get(row.get("success"), "")
        return f"{row.get('category', '')} {row.get('object', '')} {label}"

    def annotate(self, image: np.ndarray, row: Sample) -> np.ndarray:
        """The grasp axis across the crop's centre (it runs along +u), green if held, red if not,
        with the jaws' contact width; drawn at 4x so that the 32-pixel crop shows it."""
        if "success" not in row:
            return image
        scale = 4
        big = cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
        half = 0.5 * row["grasp_width"] * row["K"][0, 0] / row["grasp_depth"] * CROP / WINDOW * scale
        c = CROP * scale / 2
        colour = (0, 200, 0) if row["success"] else (220, 0, 0)
        a, b = (int(round(c - half)), int(round(c))), (int(round(c + half)), int(round(c)))
        cv2.line(big, a, b, colour, 2, cv2.LINE_AA)
        for x, _ in (a, b):
            cv2.line(big, (x, int(c) - 6), (x, int(c) + 6), colour, 2, cv2.LINE_AA)
        return big


def positive_rates(dataset) -> dict[str, dict[str, float]]:
    """Per category: the positive rate over all trials, and the mean, spread and range of the
    per-object positive rates (the thesis' Fig. 7.6); `mvgen info` shows them."""
    per_object: dict[tuple[str, int], list[bool]] = {}
    for split in dataset.splits:
        table = dataset.read_table(split, ["category", "object", "success"])
        for cat, obj, ok in zip(*(table.column(n).to_pylist() for n in ("category", "object", "success")),
                                strict=True):
            per_object.setdefault((cat, obj), []).append(ok)
    out: dict[str, dict[str, float]] = {}
    for cat in sorted({c for c, _ in per_object}):
        rates = np.array([np.mean(v) for (c, _), v in per_object.items() if c == cat])
        trials = np.concatenate([v for (c, _), v in per_object.items() if c == cat])
        out[cat] = {"positive_rate": float(trials.mean()), "objects": len(rates),
                    "object_rate_mean": float(rates.mean()), "object_rate_std": float(rates.std()),
                    "object_rate_min": float(rates.min()), "object_rate_max": float(rates.max())}
    return out
