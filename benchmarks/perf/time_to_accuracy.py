"""Time to accuracy: the validation metric against training seconds, fp32 and bf16 in one run.

One configuration per chapter, through the path of ``mvbench run`` (`benchmarks.runner.prepare`,
the task kind's episodes and its ``evaluate`` on ``val_ic``, the method built with the registry's
hyperparameters, the kind's threads):

- chapter 3: ShapeNet1D CNP (CA), 900 steps as published, validated every 90; the target is a val_ic
  angular error of 50 degrees, which the three published seeds (leaderboard/results, curves
  ``validation``) first reach at step 450-540 of 900 and end at 44-46.
- chapter 4: Occlusion-MCMS GAML, 1,000 steps as published, validated every 100; the headline (ADD(-S)
  accuracy at 0.1 d) is still at its floor there (0-2 %), so the target is the keypoint-offset L1
  ``kp_l1`` on val_ic: 0.175 m, where the three published seeds end (0.172-0.173 m).

The precisions train side by side on the same batches, a step of each in turn (which goes first
alternates), so that load from other work on a shared machine falls on both alike; each has its own
torch RNG state, so each follows the trajectory a lone `mvbench run` at that precision would.
Seconds are wall-clock seconds of training only (``train_step``); the validation passes are timed
apart, and the CPU time of the steps is reported too (it does not count the time the process waited
for a core, so it is the steadier figure on a shared machine). ``--quick`` runs
the tiny presets for a few dozen steps (a check that it runs, not a measurement; the tiny sets
overfit within them), and its target is the level every precision reaches, the worst of their bests.
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import dataclass, field
from typing import Any

import torch

from benchmarks.environment import torch_threads
from benchmarks.perf import Figure
from benchmarks.perf.training import precisions


@dataclass(frozen=True)
class Config:
    label: str
    dataset: str
    method: str
    metric: str  # on val_ic, lower is better
    unit: str
    target: float  # the full run's fixed target
    steps: int
    eval_every: int
    quick_steps: int
    quick_eval_every: int
    hparams: dict[str, Any] = field(default_factory=dict)


CONFIGS = (
    Config("chapter 3: ShapeNet1D CNP (CA)", "shapenet1d", "cnp", "angular_err_deg", "deg", 50.0, 900, 90,
           100, 20, {"aggregator": "ca"}),
    Config("chapter 4: Occlusion-MCMS GAML", "mcms-occlusion", "gaml", "kp_l1", "m", 0.175, 1000, 100,
           60, 20),
)


@dataclass
class Curve:
    points: list[tuple[int, float, float, float]] = field(default_factory=list)  # step, s, CPU s, metric
    train_seconds: float = 0.0
    cpu_seconds: float = 0.0  # process CPU time of the training steps, all threads
    eval_seconds: float = 0.0
    evals: int = 0

    def time_to(self, target: float) -> tuple[int, float, float] | None:
        """(step, seconds, CPU seconds) of the first validation at or below ``target``; None if none is."""
        return next(((s, t, c) for s, t, c, v in self.points if v <= target), None)

    def best(self) -> float:
        return min(v for *_, v in self.points)


def measure(config: Config, preset: str, steps: int, eval_every: int, seed: int = 0,
            log=lambda message: None) -> tuple[dict[str, Curve], float]:
    """Train ``config`` at every precision this CPU has, side by side: precision -> its curve, and
    the seconds the episode path took for all the batches (shared by the precisions)."""
    from benchmarks.runner import RunConfig, ensure_dataset, prepare

    with tempfile.TemporaryDirectory() as out:  # prepare() refuses a run whose record exists
        prepared = {p: prepare(RunConfig(config.method, config.dataset, preset, seed, steps, eval_every,
                                         out=out, hparams=config.hparams, precision=p))
                    for p in precisions()}
    first = next(iter(prepared.values()))
    bench = first.bench
    data = ensure_dataset(bench, preset, log=log)
    task = first.task_class(bench, data, first.plan)
    curves = {p: Curve() for p in prepared}
    with torch_threads(first.threads):
        methods, rng = {}, {}
        for p, prep in prepared.items():
            torch.manual_seed(seed)  # as the runner does before building the method
            methods[p] = prep.method_class(task.spec, prep.hparams, seed, prep.device,
                                           precision=prep.precision)
            rng[p] = torch.get_rng_state()
        episodes = task.train_episodes(seed, steps, 0)
        order, loading = list(prepared), 0.0
        for step in range(1, steps + 1):
            start = time.perf_counter()
            batch = episodes[step - 1]
            loading += time.perf_counter() - start
            for p in order if step % 2 else order[::-1]:
                torch.set_rng_state(rng[p])
                start, cpu = time.perf_counter(), time.process_time()
                methods[p].train_step(batch.to(first.device))
                curves[p].train_seconds += time.perf_counter() - start
                curves[p].cpu_seconds += time.process_time() - cpu
                rng[p] = torch.get_rng_state()
            if step % eval_every == 0 or step == steps:
                for p in order:
                    torch.set_rng_state(rng[p])
                    start = time.perf_counter()
                    value = task.evaluate(methods[p], "val_ic", first.device)[config.metric]
                    curves[p].eval_seconds += time.perf_counter() - start
                    curves[p].evals += 1
                    rng[p] = torch.get_rng_state()
                    curves[p].points.append((step, curves[p].train_seconds, curves[p].cpu_seconds,
                                             float(value)))
                    log(f"{config.label}, {p}: step {step}, {curves[p].train_seconds:.0f} s, "
                        f"val_ic {config.metric} {value:.4g}")
    return curves, loading


def figures(config: Config, curves: dict[str, Curve], loading: float, target: float, case: str
            ) -> list[Figure]:
    steps = next(iter(curves.values())).points[-1][0]
    metric = f"val_ic {config.metric}"
    out = [Figure(case, "seconds per batch from the episode path (decoding, sampling)", loading / steps, "s")]
    for p, curve in curves.items():
        out += [Figure(case, f"{p}: {metric} at step {s} ({t:.0f} s, {c:.0f} CPU s of training)", v,
                       config.unit) for s, t, c, v in curve.points]
    for p, curve in curves.items():
        reached = curve.time_to(target)
        when = f"step {reached[0]}" if reached else f"not reached in {steps} steps"
        out += [
            Figure(case, f"{p}: seconds per training step", curve.train_seconds / steps, "s"),
            Figure(case, f"{p}: CPU seconds per training step (all threads)", curve.cpu_seconds / steps, "s"),
            Figure(case, f"{p}: seconds per validation pass", curve.eval_seconds / max(curve.evals, 1), "s"),
            Figure(case, f"{p}: best {metric}", curve.best(), config.unit),
            Figure(case, f"{p}: training seconds to {metric} <= {target:.4g} ({when})",
                   reached[1] if reached else math.nan, "s"),
            Figure(case, f"{p}: training CPU seconds to the target", reached[2] if reached else math.nan,
                   "s"),
        ]
    fp32, bf16 = (curves[p].time_to(target) if p in curves else None for p in ("fp32", "bf16"))
    if fp32 and bf16:
        out += [Figure(case, "bf16 speed-up in time to the target", fp32[1] / bf16[1], "x"),
                Figure(case, "bf16 speed-up in CPU time to the target", fp32[2] / bf16[2], "x")]
    return out


def run(quick: bool = False, log=lambda message: None) -> list[Figure]:
    preset = "tiny" if quick else "small"
    out = []
    for config in CONFIGS:
        steps, every = ((config.quick_steps, config.quick_eval_every) if quick
                        else (config.steps, config.eval_every))
        curves, loading = measure(config, preset, steps, every, log=log)
        target = max(curve.best() for curve in curves.values()) if quick else config.target
        case = f"time-to-accuracy, {config.label} ({preset}, {steps} steps, val_ic every {every}, seed 0)"
        out += figures(config, curves, loading, target, case)
    return out
