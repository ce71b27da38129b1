"""Training speed per method family and precision: images/s and the share of the CPU's matmul peak.

Batches are built in memory, so a figure is the method alone (forward, loss, backward and the
optimiser step; no episode loading):

- regression (CNP, MAML): the thesis' shape, 10 tasks of 15 context and 15 target grey 128x128
  images with an azimuth label (ShapeNet1D's; Distractor's differs only in the label): 300 images
  a step, on torch's threads (the regression kind's default).
- pose (GAML, Vanilla-ML, FFB6D-lite): as the registry runs MCMS, 4 tasks of 12 RGB-D images
  (5 context, 7 targets) of 128x96 with 256 seed points, 30 % of them on the object, hidden 64:
  48 images a step, on one thread (the pose kind's default).

Every family runs at each precision torch can compute on this CPU (fp32, and bf16 where oneDNN has
it), side by side. The peak is the best of a few 2048x2048 matrix products on the same threads, in
float32 and in bfloat16. FLOPs per step are counted, not estimated: `FlopCounterMode` over one step
(convolutions and matrix products, forward and backward; elementwise work is not counted), so the
share of the peak is how much of the matrix units the step's matrix work keeps busy; bf16 steps are
set against the bf16 peak. Each time is the fastest of a few timed steps after one untimed warm-up
step: the fastest is the least disturbed by other work on a shared machine.
"""

from __future__ import annotations

import math
import time
from typing import Any

import torch

from benchmarks.environment import runs_bf16, torch_threads
from benchmarks.perf import Figure

TASKS, CONTEXT, TARGETS, IMAGE = 10, 15, 15, (1, 128, 128)
POSE_TASKS, POSE_CONTEXT, POSE_TARGETS, POSE_POINTS, POSE_SIZE = 4, 5, 7, 256, (96, 128)  # (H, W)
PEAK_SIDE = 2048


def thesis_batch(seed: int = 0):
    """A random batch of TASKS x (CONTEXT + TARGETS) images in [0, 1] with angles in [0, 2 pi)."""
    from baselines.api import Batch

    g = torch.Generator().manual_seed(seed)
    x = torch.rand(TASKS, CONTEXT + TARGETS, *IMAGE, generator=g)
    y = torch.rand(TASKS, CONTEXT + TARGETS, 1, generator=g) * 2 * math.pi
    return Batch(x[:, :CONTEXT], y[:, :CONTEXT], x[:, CONTEXT:], y[:, CONTEXT:])


def pose_batch(seed: int = 0, on_object: float = 0.3):
    """A random `PoseBatch` of MCMS's training shape: what costs is the shapes and the number of
    object points (segmentation and offsets are trained on them), not the values."""
    from baselines.api import KEYPOINTS, PoseBatch

    g = torch.Generator().manual_seed(seed)
    h, w = POSE_SIZE

    def images(n: int) -> dict[str, torch.Tensor]:
        b, m = POSE_TASKS, POSE_POINTS
        pixels = torch.randint(0, h * w, (b, n, m), generator=g)
        return {"rgb": torch.rand(b, n, 3, h, w, generator=g),
                "points": torch.rand(b, n, m, 3, generator=g) * 0.2 + torch.tensor([0.0, 0.0, 0.6]),
                "pixels": pixels, "seg": (torch.rand(b, n, m, generator=g) < on_object).float(),
                "offsets": 0.1 * torch.randn(b, n, m, KEYPOINTS, 3, generator=g)}

    c, t = images(POSE_CONTEXT), images(POSE_TARGETS)
    return PoseBatch(
        context_rgb=c["rgb"], context_points=c["points"], context_pixels=c["pixels"], context_seg=c["seg"],
        context_offsets=c["offsets"], target_rgb=t["rgb"], target_points=t["points"],
        target_pixels=t["pixels"], target_seg=t["seg"], target_offsets=t["offsets"],
        keypoints=0.05 * torch.randn(POSE_TASKS, KEYPOINTS, 3, generator=g),
        target_R=torch.eye(3).expand(POSE_TASKS, POSE_TARGETS, 3, 3).clone(),
        target_t=torch.zeros(POSE_TASKS, POSE_TARGETS, 3))


def best_step_seconds(method: Any, batch: Any, steps: int) -> float:
    """The fastest of ``steps`` timed ``method.train_step(batch)`` calls after one warm-up call."""
    method.train_step(batch)
    seconds = []
    for _ in range(steps):
        start = time.perf_counter()
        method.train_step(batch)
        seconds.append(time.perf_counter() - start)
    return min(seconds)


def tasks_per_second(method: Any, batch: Any, steps: int) -> float:
    """Tasks/s of the fastest of ``steps`` timed ``method.train_step(batch)`` calls after one warm-up."""
    return batch.context_x.shape[0] / best_step_seconds(method, batch, steps)


def step_flops(method: Any, batch: Any) -> float:
    """FLOPs of one ``train_step`` as `FlopCounterMode` counts them (it trains the method one step)."""
    from torch.utils.flop_counter import FlopCounterMode

    with FlopCounterMode(display=False) as counter:
        method.train_step(batch)
    return float(counter.get_total_flops())


def matmul_peak(dtype: torch.dtype, repeats: int = 5) -> float:
    """FLOP/s of the best of ``repeats`` PEAK_SIDE x PEAK_SIDE matrix products in ``dtype``."""
    g = torch.Generator().manual_seed(0)
    a, b = (torch.rand(PEAK_SIDE, PEAK_SIDE, generator=g).to(dtype) for _ in range(2))
    torch.mm(a, b)
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        torch.mm(a, b)
        best = min(best, time.perf_counter() - start)
    return 2 * PEAK_SIDE**3 / best


def precisions() -> list[str]:
    """fp32, and bf16 where torch has bfloat16 kernels on this CPU (native or emulated)."""
    return ["fp32", "bf16"] if runs_bf16("cpu") else ["fp32"]


def families(quick: bool) -> dict[str, list[tuple[str, str, dict[str, Any]]]]:
    """kind -> [(label, method, hyperparameters)], with the registry's settings for the datasets."""
    regression = [("CNP (CA)", "cnp", {"aggregator": "ca"}), ("MAML (head)", "maml", {"adapt": "head"})]
    pose = [("GAML", "gaml", {"hidden": 64})]
    if not quick:
        regression = [("CNP (mean)", "cnp", {"aggregator": "mean"}), ("CNP (max)", "cnp", {}),
                      ("CNP (max, FCL)", "cnp", {"fcl_weight": 1.0}),
                      ("CNP (BA)", "cnp", {"aggregator": "ba"}), *regression]
        pose += [("Vanilla-ML", "gaml", {"hidden": 64, "decoder": "vanilla-ml"}),
                 ("FFB6D-lite", "ffb6d-lite", {"hidden": 64})]
    return {"regression": regression, "pose": pose}


def _build(method: str, hparams: dict[str, Any], precision: str) -> Any:
    from baselines.api import TaskSpec
    from benchmarks.registry import METHODS
    from generators.registry import resolve

    cls = resolve(METHODS.get(method).ref)
    if method in ("gaml", "ffb6d-lite"):
        return cls(None, hparams, 0, "cpu", precision=precision)
    return cls(TaskSpec(IMAGE, 1, "angle", 2 * math.pi), hparams, 0, "cpu", precision=precision)


def run(quick: bool = False) -> list[Figure]:
    from benchmarks.environment import native_bf16
    from benchmarks.pose.task import PoseTask
    from benchmarks.regression.task import RegressionTask

    steps = 2 if quick else 4
    kinds = {"regression": (RegressionTask.default_threads, thesis_batch(), TASKS * (CONTEXT + TARGETS),
                            f"{TASKS} tasks x ({CONTEXT} + {TARGETS}) images of {'x'.join(map(str, IMAGE))}"),
             "pose": (PoseTask.default_threads, pose_batch(), POSE_TASKS * (POSE_CONTEXT + POSE_TARGETS),
                      f"{POSE_TASKS} tasks x ({POSE_CONTEXT} + {POSE_TARGETS}) RGB-D images of "
                      f"{POSE_SIZE[1]}x{POSE_SIZE[0]}, {POSE_POINTS} points")}
    native = "native" if native_bf16("cpu") else "emulated (no avx512_bf16/amx_bf16)"
    figures = []
    for kind, entries in families(quick).items():
        kind_threads, batch, images, shape = kinds[kind]
        with torch_threads(kind_threads) as n:
            case = f"training, {kind} ({shape}; CPU, {n} thread{'s' * (n > 1)}, best of {steps} steps)"
            peak = {p: matmul_peak(torch.float32 if p == "fp32" else torch.bfloat16) for p in precisions()}
            for p, value in peak.items():
                figures.append(Figure(case, f"matmul peak {PEAK_SIDE}x{PEAK_SIDE}, {p}"
                                      + (f" ({native})" if p == "bf16" else ""), value / 1e9, "GFLOP/s"))
            for label, method, hparams in entries:
                torch.manual_seed(0)
                flops = step_flops(_build(method, hparams, "fp32"), batch)
                figures.append(Figure(case, f"{label}: counted FLOPs per step", flops / 1e9, "GFLOP"))
                rate = {}
                for p in peak:
                    torch.manual_seed(0)
                    seconds = best_step_seconds(_build(method, hparams, p), batch, steps)
                    rate[p] = images / seconds
                    figures += [
                        Figure(case, f"{label}, {p}: train_step", rate[p], "images/s"),
                        Figure(case, f"{label}, {p}: share of the {p} matmul peak",
                               100 * flops / seconds / peak[p], "%"),
                    ]
                if "bf16" in rate:
                    figures.append(Figure(case, f"{label}: bf16 speed-up", rate["bf16"] / rate["fp32"], "x"))
    return figures
