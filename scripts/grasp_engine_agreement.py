"""Do mujoco and pybullet agree on a bottle grasp? The same grasps executed in both engines.

For ``--objects`` bottles per shape (instances 0, 1, ... at asset seed 0, heterogeneous unless
``--homogeneous``), each at a random pose drawn as the Bottles recipe draws it, ``--grasps``
antipodal candidates are sampled on mujoco's depth image (the recipe's sampler) and each is executed
in mujoco (`BottleSim`) and in pybullet (`BulletBottleSim`: the same cylinders, masses, inertias and
frictions). Prints per shape the positive rate in each engine and the rate of agreeing outcomes, the
confusion counts, Cohen's kappa (agreement beyond what the two positive rates give by chance), the
same for narrow (contact width under 3 cm: necks and caps) and wide grasps, and each engine's trials
per second (simulation alone, one process).

    nice -n 19 .venv/bin/python scripts/grasp_engine_agreement.py --objects 2 --grasps 40
"""

# ruff: noqa: I001
from __future__ import annotations

import argparse
import time

# generators first (hence no import sorting here): its portable NumPy settings
import generators  # noqa: F401
import numpy as np

from generators.physics.bottles import CATEGORIES, make_bottle
from generators.physics.grasping import sample_grasps
from generators.physics.mujoco_gripper import BottleSim
from generators.physics.pybullet_gripper import BulletBottleSim
from generators.physics.trials import PLACEMENT

NARROW = 0.03  # metres of contact width: a grasp across a neck or a cap


def kappa(a: np.ndarray, b: np.ndarray) -> float:
    """Cohen's kappa of two binary outcome vectors (nan when chance agreement is 1)."""
    observed = float(np.mean(a == b))
    pa, pb = a.mean(), b.mean()
    chance = float(pa * pb + (1 - pa) * (1 - pb))
    return float("nan") if chance == 1 else (observed - chance) / (1 - chance)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=2, help="bottles per shape")
    parser.add_argument("--grasps", type=int, default=40, help="grasps per bottle")
    parser.add_argument("--categories", default=",".join(CATEGORIES))
    parser.add_argument("--homogeneous", action="store_true")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    outcomes: dict[str, dict[str, list[bool]]] = {}
    widths: list[float] = []
    seconds = {"mujoco": 0.0, "pybullet": 0.0}
    rng = np.random.default_rng(args.seed)
    print("shape      object  mujoco+  pybullet+  agree")
    for category in args.categories.split(","):
        per = outcomes.setdefault(category, {"mujoco": [], "pybullet": []})
        for instance in range(args.objects):
            bottle = make_bottle(category, instance, 0, args.homogeneous)
            pose = (*rng.uniform(-PLACEMENT, PLACEMENT, 2), float(rng.uniform(0, 2 * np.pi)))
            sims = {"mujoco": BottleSim(bottle, pose), "pybullet": BulletBottleSim(bottle, pose)}
            grasps = sample_grasps(sims["mujoco"].depth(), sims["mujoco"].camera, args.grasps, rng)
            widths += [g.width for g in grasps]
            got = {}
            for engine, sim in sims.items():
                start = time.perf_counter()
                got[engine] = np.array([sim.execute(g).success for g in grasps])
                seconds[engine] += time.perf_counter() - start
                sim.close()
                per[engine] += got[engine].tolist()
            rates = f"{got['mujoco'].mean():7.2f}  {got['pybullet'].mean():9.2f}"
            print(f"{category:<10} {instance:>6}  {rates}  {np.mean(got['mujoco'] == got['pybullet']):5.2f}")
    print("\nshape      grasps  mujoco+  pybullet+  agree  M+B-  M-B+  kappa")
    every = {e: np.concatenate([np.array(v[e], bool) for v in outcomes.values()]) for e in seconds}
    narrow = np.array(widths) < NARROW
    rows = [(c, np.array(v["mujoco"], bool), np.array(v["pybullet"], bool)) for c, v in outcomes.items()]
    rows += [("all", every["mujoco"], every["pybullet"]),
             ("narrow", every["mujoco"][narrow], every["pybullet"][narrow]),
             ("wide", every["mujoco"][~narrow], every["pybullet"][~narrow])]
    for name, m, b in rows:
        if not len(m):
            continue
        print(f"{name:<10} {len(m):>6}  {m.mean():7.3f}  {b.mean():9.3f}  {np.mean(m == b):5.3f}  "
              f"{int(np.sum(m & ~b)):>4}  {int(np.sum(~m & b)):>4}  {kappa(m, b):5.2f}")
    n = len(every["mujoco"])
    print("\ntrials/s: " + ", ".join(f"{e} {n / s:.1f}" for e, s in seconds.items()))


if __name__ == "__main__":
    main()
