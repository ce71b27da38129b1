"""Bottles (thesis, ConDex chapter): grasp trials on MJCF bottles with heterogeneous physics, mujoco.

Eight bottle shapes are the categories: six for training (5% of each one's objects held out, half
val_ic and half test_ic) and bottles 2 and 6 unseen (test_cc), as in the thesis' cross-category
evaluation. A bottle is a stack of components (base, body rings, shoulder, neck, cap), each scaled
by 0.8-1.2 and with its own density and friction; a contiguous run of them is denser and grippier
(`generators.physics.bottles`). 84 variants per shape and 30 grasp trials per variant, executed
in mujoco; the rows are those of the Letters dataset.

Choices the thesis leaves open:

- The bottle lies on its side at a random yaw, within 2 cm of the table centre (a top-down
  parallel-jaw grasp then closes across it, where the filling matters).
- 5% of each training shape held out, as for Letters; 30 trials per variant, as for Letters.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from generators.physics import bottles
from generators.physics.trials import GraspConfig, GraspRecipe


@dataclass(frozen=True)
class BottlesConfig(GraspConfig):
    train_categories: tuple[str, ...] = ("bottle_1", "bottle_3", "bottle_4", "bottle_5", "bottle_7",
                                         "bottle_8")
    test_categories: tuple[str, ...] = ("bottle_2", "bottle_6")
    objects_per_category: int = field(default=8, metadata={"help": "variants per shape (paper: 84)"})

    CATEGORIES = bottles.CATEGORIES
    PRESETS = {
        "tiny": {"train_categories": ("bottle_1", "bottle_3"), "test_categories": ("bottle_2",),
                 "objects_per_category": 2, "trials": 3, "objects_per_shard": 2},
        "small": {},
        "paper": {"objects_per_category": 84},
    }


class Bottles(GraspRecipe):
    name = "bottles"
    version = "1.0.0"
    description = "Grasp trials on MJCF bottles with a denser, grippier filled region (mujoco, 32x32 depth)"
    Config = BottlesConfig

    def make_object(self, category: str, instance: int, seed: int, homogeneous: bool):
        return bottles.make_bottle(category, instance, seed, homogeneous)

    def simulator(self, obj, pose, finger_force: float):
        from generators.physics.mujoco_gripper import BottleSim

        return BottleSim(obj, pose, finger_force=finger_force)
