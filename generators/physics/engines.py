"""Which simulator can build which grasp object: a grasp executed in another engine than the one
its dataset was made in (cross-simulator transfer, the thesis' sim-to-real analogue).

A Bottle is built in mujoco (`mujoco_gripper.BottleSim`, the Bottles dataset's engine) or in
pybullet (`pybullet_gripper.BulletBottleSim`: the same cylinders, masses, inertias and frictions);
a Letter only in pybullet (its dataset's engine; no MJCF letter is written). Both engines share the
camera, the gripper's dimensions, force and phases, and the success rule, so one `Grasp` runs in
either.
"""

from __future__ import annotations

from generators.errors import UsageError
from generators.physics.bottles import Bottle
from generators.physics.letters import Letter

ENGINES = ("mujoco", "pybullet")
# object kind (its `physics()["kind"]`) -> the engines that build it, the dataset's own first
BUILDS = {"bottle": ("mujoco", "pybullet"), "letter": ("pybullet",)}
RECIPE_OBJECTS = {"bottles": "bottle", "letters": "letter"}


def engines_for(recipe: str) -> tuple[str, ...]:
    """The engines that can build the objects of grasp recipe ``recipe`` (its own first)."""
    if recipe not in RECIPE_OBJECTS:
        raise UsageError(f"recipe {recipe!r} has no grasp objects (choose from: {', '.join(RECIPE_OBJECTS)})")
    return BUILDS[RECIPE_OBJECTS[recipe]]


def check_engine(recipe: str, engine: str) -> None:
    """A usage error unless ``engine`` can build ``recipe``'s objects."""
    if engine not in ENGINES:
        raise UsageError(f"unknown simulator {engine!r} (choose from: {', '.join(ENGINES)})")
    if engine not in engines_for(recipe):
        raise UsageError(f"{recipe} objects cannot be built in {engine} (only in: "
                         f"{', '.join(engines_for(recipe))})")


def simulator(obj: Bottle | Letter, engine: str, pose: tuple[float, float, float], finger_force: float):
    """``obj`` on the table at ``pose`` in ``engine``: a `grasping.GraspSimulator`."""
    if isinstance(obj, Bottle) and engine == "mujoco":
        from generators.physics.mujoco_gripper import BottleSim

        return BottleSim(obj, pose, finger_force=finger_force)
    if isinstance(obj, Bottle) and engine == "pybullet":
        from generators.physics.pybullet_gripper import BulletBottleSim

        return BulletBottleSim(obj, pose, finger_force=finger_force)
    if isinstance(obj, Letter) and engine == "pybullet":
        from generators.physics.pybullet_gripper import LetterSim

        return LetterSim(obj, pose, finger_force=finger_force)
    raise UsageError(f"a {type(obj).__name__.lower()} cannot be built in {engine}")
