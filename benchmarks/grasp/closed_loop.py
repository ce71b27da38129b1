"""Closed-loop grasp accuracy (thesis Eq. 7.4): the thesis' robot experiment, in simulation.

Each test object is rebuilt in its own simulator with its true physics, at the pose its trials were
recorded in (the recipe's ``make_object`` and ``simulator``: pybullet for Letters, mujoco for
Bottles). For each of its ``trials`` trials (the recipe's trials per object: 30 at ``small``) the
method scores ``candidates`` freshly sampled antipodal candidates (DexNet 2.0's sampler, on the
object's overhead depth image), the best is executed, and its outcome counted. Two contexts:

- ``fixed``: ``context`` of the object's recorded trials, drawn at random once (the thesis' ConDex
  with randomly collected contexts);
- ``accumulated``: empty at first; each executed grasp and its outcome join the context of the next
  choice (the thesis' ConDex (accumulated), Eq. 7.5).

A method that ignores the context makes the same choices in both (DexNet; random grasping draws
anew each time, so its two accuracies are two samples of chance). The candidates of
an object's trial t, and its fixed context, come from the evaluation stream of its task number, so
every method is offered the same candidates. Each context runs in a fresh simulator (pybullet's
caches make an outcome depend slightly on the trials before it in the same one).

With ``engine`` the objects are rebuilt in another simulator than their dataset's
(`generators.physics.engines`: a Bottle in pybullet, with the same geometry, masses and frictions)
and the whole loop runs there: its depth image, the candidates sampled on it and the executed
grasps; the fixed context is still the recorded trials, from the dataset's own engine. A model
trained on mujoco's trials and executed in pybullet: cross-simulator transfer, the thesis'
sim-to-real analogue (its Fig. 7.11 trains on mujoco Bottles and grasps with a real robot).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import torch

from baselines.api import GraspBatch, Method
from benchmarks.grasp.episodes import GraspIndex
from benchmarks.sampling import eval_rng
from generators.errors import UsageError
from generators.physics.grasping import Grasp, crop, sample_grasps

CLOSED_LOOP_STREAM = 3  # spawn key within EVAL_SEED, apart from benchmarks.sampling's 1 and 2
MODES = ("fixed", "accumulated")
Context = tuple[np.ndarray, np.ndarray, np.ndarray]  # crops (K, 1, H, W), z (K, 1), outcomes (K, 1)


@dataclass
class ClosedLoop:
    """Outcomes of the executed grasps, (objects, trials) bool, per context mode."""

    outcomes: dict[str, np.ndarray]
    seconds: float  # wall time of the trials (simulation, sampling and scoring)

    def accuracy(self, mode: str) -> float:
        return float(self.outcomes[mode].mean())

    def per_trial(self, mode: str) -> list[float]:
        """The accuracy at trial t = 1, 2, ... over the objects (the accumulated context's learning)."""
        return self.outcomes[mode].mean(0).tolist()


def simulators(index: GraspIndex, engine: str | None = None):
    """(make(task) -> simulator, trials per object) for the split's dataset, from its card: in the
    recipe's own simulator, or in ``engine``."""
    from generators.cli_support import recipe_class
    from generators.physics import engines

    card = index.dataset.card
    recipe = recipe_class(card.recipe)()
    if not hasattr(recipe, "simulator"):
        raise UsageError(f"{card.name}: recipe {card.recipe!r} has no grasp simulator for the closed loop")
    if engine is not None:
        engines.check_engine(card.recipe, engine)
    config = recipe.Config.from_dict(card.config)
    table = index.dataset.read_table(index.split, ["category", "object", "object_pose"])
    keys = zip(table.column("category").to_pylist(), table.column("object").to_pylist(), strict=True)
    poses = dict(zip(keys, table.column("object_pose").to_pylist(), strict=True))

    def make(task: int):
        category, instance = index.task_keys[task][:2]
        obj = recipe.make_object(category, instance, config.asset_seed, config.homogeneous)
        pose = tuple(poses[(category, instance)])
        if engine is None:
            return recipe.simulator(obj, pose, config.finger_force)
        return engines.simulator(obj, engine, pose, config.finger_force)

    return make, config.trials


def _candidates(depth: np.ndarray, camera, trials: int, candidates: int, rng: np.random.Generator,
                where: str) -> list[list[Grasp]]:
    """``candidates`` fresh antipodal grasps for each of ``trials`` trials."""
    grasps = sample_grasps(depth, camera, trials * candidates, rng)
    if not grasps:
        raise RuntimeError(f"no antipodal grasp candidate on {where}")
    # rarely fewer candidates than asked exist: the missing ones repeat drawn ones
    grasps += [grasps[int(i)] for i in rng.integers(len(grasps), size=trials * candidates - len(grasps))]
    return [grasps[t * candidates:(t + 1) * candidates] for t in range(trials)]


def _scores(method: Method, context: Context, crops: np.ndarray, z: np.ndarray, device: str) -> np.ndarray:
    """The method's quality of each candidate of one object (outcomes unknown: zeros as targets)."""
    arrays = (*context, crops, z, np.zeros_like(z))
    batch = GraspBatch(*(torch.from_numpy(np.ascontiguousarray(a))[None] for a in arrays)).to(device)
    with torch.no_grad():
        return method.predict(batch)[0, :, 0].cpu().numpy()


def _trials(method: Method, sim, offers: list[list[Grasp]], context: Context, accumulate: bool,
            device: str) -> np.ndarray:
    """Execute the best-scored candidate of each trial; the outcomes, (trials,) bool."""
    depth = sim.depth()
    outcomes = np.zeros(len(offers), bool)
    for t, grasps in enumerate(offers):
        crops = np.stack([crop(depth, g) for g in grasps])[:, None].astype(np.float32)
        z = np.array([[g.depth] for g in grasps], np.float32)
        best = int(np.argmax(_scores(method, context, crops, z, device)))
        outcomes[t] = sim.execute(grasps[best]).success
        if accumulate:
            trial = (crops[best:best + 1], z[best:best + 1], np.array([[float(outcomes[t])]], np.float32))
            context = tuple(np.concatenate([c, new]) for c, new in zip(context, trial, strict=True))
    return outcomes


def run_closed_loop(method: Method, index: GraspIndex, context: int, candidates: int, device: str,
                    tasks: list[int] | None = None, engine: str | None = None) -> ClosedLoop:
    """Every object of ``index`` (or ``tasks``), ``trials`` executed grasps per context mode, in
    each object's own simulator or in ``engine``."""
    make, trials = simulators(index, engine)
    tasks = list(range(len(index))) if tasks is None else tasks
    outcomes = {m: np.zeros((len(tasks), trials), bool) for m in MODES}
    start = time.perf_counter()
    for n, task in enumerate(tasks):
        rows = index.tasks[task]
        fixed = eval_rng(task, (CLOSED_LOOP_STREAM, 1)).choice(rows, min(context, len(rows)), replace=False)
        offers = None  # the same candidates for both modes: the scenes are the same
        for mode in MODES:
            sim = make(task)
            try:
                offers = offers or _candidates(sim.depth(), sim.camera, trials, candidates,
                                               eval_rng(task, (CLOSED_LOOP_STREAM,)),
                                               str(index.task_keys[task]))
                start_context = index.arrays(fixed if mode == "fixed" else rows[:0])
                outcomes[mode][n] = _trials(method, sim, offers, start_context, mode == "accumulated", device)
            finally:
                sim.close()
    return ClosedLoop(outcomes, time.perf_counter() - start)
