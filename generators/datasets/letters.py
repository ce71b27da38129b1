"""Letters (thesis, ConDex chapter): grasp trials on URDF letters with heterogeneous physics, pybullet.

Ten letter shapes are the categories: eight for training (5% of each one's objects held out for
intra-category evaluation, half val_ic and half test_ic) and two unseen (test_cc). A letter is
built from bars of cubes; instances vary the cubes per bar and the cube size, and every cube has
its own mass and friction (`generators.physics.letters`). Every object gets 30 DexNet-2.0-style
antipodal grasp trials executed by a free-floating parallel-jaw gripper in pybullet; each row is
a 32x32 depth crop rotated to the grasp axis (from a 96x96 window), the grasp depth, the label and
the grasp in the image and the world. Paper: 10 x 210 = 2,100 objects, 63,000 observations.

Choices the thesis leaves open:

- 210 objects in every category (the thesis: 200-250 per category, 2,100 in all); S and plus
  are the unseen categories (the thesis does not name them).
- The letter lies flat at a random yaw, within 2 cm of the table centre, seen from 0.6 m above.
- A trial succeeds when, after a 10 cm lift and a 0.25 s hold, both fingers still touch the
  letter, it no longer touches the table and its centre of mass rose at least 5 cm.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from generators.physics import letters
from generators.physics.trials import GraspConfig, GraspRecipe


@dataclass(frozen=True)
class LettersConfig(GraspConfig):
    train_categories: tuple[str, ...] = ("I", "L", "T", "U", "H", "E", "F", "O")
    test_categories: tuple[str, ...] = ("S", "plus")
    objects_per_category: int = field(default=21, metadata={"help": "objects per category (paper: 210)"})

    CATEGORIES = letters.CATEGORIES
    PRESETS = {
        # 3 objects of each training letter, one each in train, val_ic and test_ic (the benchmark
        # selects on val_ic); 4 trials give a context of up to 3 grasps
        "tiny": {"train_categories": ("I", "L"), "test_categories": ("S",), "objects_per_category": 3,
                 "held_out": 0.5, "trials": 4, "objects_per_shard": 2},
        "small": {},
        "paper": {"objects_per_category": 210},
    }


class Letters(GraspRecipe):
    name = "letters"
    version = "1.1.0"
    description = "Grasp trials on URDF letters with per-cube mass and friction (pybullet, 32x32 depth)"
    Config = LettersConfig

    def make_object(self, category: str, instance: int, seed: int, homogeneous: bool):
        return letters.make_letter(category, instance, seed, homogeneous)

    def simulator(self, obj, pose, finger_force: float):
        from generators.physics.pybullet_gripper import LetterSim

        return LetterSim(obj, pose, finger_force=finger_force)
