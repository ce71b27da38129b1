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
- 5% of each training shape held out at `paper`, as for Letters; 25% at `small` (2 of 8 variants,
  so that val_ic is not empty); 30 trials per variant, as for Letters.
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
    # 5% of 8 variants is one, all of it test_ic: 25% gives each training shape one val_ic variant
    held_out: float = field(default=0.25, metadata={
        "help": "fraction of each training shape's variants held out (half val_ic, half test_ic; "
                "paper: 0.05)",
        "min": 0.0, "below": 1.0})

    CATEGORIES = bottles.CATEGORIES
    PRESETS = {
        "tiny": {"train_categories": ("bottle_1", "bottle_3"), "test_categories": ("bottle_2",),
                 "objects_per_category": 3, "held_out": 0.5, "trials": 4, "objects_per_shard": 2},
        "small": {},
        "paper": {"objects_per_category": 84, "held_out": 0.05},
    }


class Bottles(GraspRecipe):
    name = "bottles"
    version = "1.1.0"
    description = "Grasp trials on MJCF bottles with a denser, grippier filled region (mujoco, 32x32 depth)"
    Config = BottlesConfig

    def make_object(self, category: str, instance: int, seed: int, homogeneous: bool):
        return bottles.make_bottle(category, instance, seed, homogeneous)

    def simulator(self, obj, pose, finger_force: float):
        from generators.physics.mujoco_gripper import BottleSim

        return BottleSim(obj, pose, finger_force=finger_force)
