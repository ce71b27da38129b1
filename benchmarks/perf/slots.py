"""The slot hosts (issue #28): training images/s and peak memory of Slot Attention and IODINE with
each init, and the clustering inits' own cost against image size and mean-shift seeds.

Training: random 64x64 images in batches of 16 (the discovery kind's batch), K = 5, the hosts'
default widths, one torch thread (the kind's default), fp32; one untimed step first (it also
creates Adam's state); forward, loss, backward and optimiser step; the mean slot count (mean-shift
finds 19-20 of its 20 seeds in these noise images). Then the peak memory of one more step, per
image, and of a Slot Attention step (random and meanshift init) at 32, 64 and 128 px in batches of
4. The init's own cost: `kmeans` (M = 2K = 10) and `mean_shift` (sigma and epsilon the hosts'
defaults) over the 32-d per-pixel features of an H x H image, in batches of 8, for H = 32 .. 256
and 10, 20, 40 seeds: ms per image and peak memory per image.

Peak memory (`peak_bytes`): the torch profiler's memory events (every allocation and free of
torch's CPU allocator, with its time) summed in time order; the peak of that running sum is the most
tensor memory alive at once during the call beyond what was alive before it (inputs, weights and
optimiser state are not counted; autograd's saved tensors and the gradients are). The CPU allocator
keeps no peak statistic of its own, and RSS would add the allocator's and the interpreter's slack.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import torch

from benchmarks.perf import Figure

INITS = {"slot-attention": ("random", "kmeans", "kmeans-direct", "kmeans-shared", "pw", "meanshift",
                            "meanshift-direct"),
         "iodine": ("random", "kmeans", "kmeans-shared", "pw", "meanshift")}
MIB = 2**20


def peak_bytes(fn: Callable[[], object]) -> int:
    """The most bytes of tensors allocated by ``fn`` and alive at one time while it runs (CPU)."""
    from torch.profiler import ProfilerActivity, profile

    with profile(activities=[ProfilerActivity.CPU], profile_memory=True) as prof:
        fn()
    events = sorted((e.start_ns(), e.nbytes()) for e in prof.profiler.kineto_results.events()
                    if e.name() == "[memory]")
    live = peak = 0
    for _, nbytes in events:
        live += nbytes
        peak = max(peak, live)
    return peak


def _host(method: str, init: str, side: int):
    from baselines.api import TaskSpec
    from benchmarks.registry import METHODS
    from generators.registry import resolve

    torch.manual_seed(0)
    return resolve(METHODS.get(method).ref)(TaskSpec((3, side, side), 0), {"init": init})


def _training(quick: bool) -> list[Figure]:
    from baselines.api import DiscoveryBatch

    out = []
    steps, side, size = (1, 32, 2) if quick else (3, 64, 16)  # quick: a check that the case runs
    batch = DiscoveryBatch(torch.rand(size, 3, side, side, generator=torch.Generator().manual_seed(0)))
    for method, inits in INITS.items():
        for init in inits[:1] if quick else inits:
            model = _host(method, init, side)
            model.train_step(batch)
            start = time.perf_counter()
            for _ in range(steps):
                slots = model.train_step(batch)["slots"]
            rate = steps * size / (time.perf_counter() - start)
            peak = peak_bytes(lambda m=model: m.train_step(batch)) / size / MIB
            case = f"{method} init={init}: training, {side} px, batch {size}"
            # the slot count drives the cost (each slot is decoded); mean-shift's is what it finds
            out += [Figure("slots", case, rate, "images/s"),
                    Figure("slots", f"{case}: peak", peak, "MiB/image"),
                    Figure("slots", f"{case}: slots", slots, "per image")]
    for side in (16, 32) if quick else (32, 64, 128):
        images = DiscoveryBatch(torch.rand(4, 3, side, side, generator=torch.Generator().manual_seed(0)))
        for init in ("random", "meanshift"):
            model = _host("slot-attention", init, side)
            model.train_step(images)
            peak = peak_bytes(lambda m=model, b=images: m.train_step(b)) / 4 / MIB
            out.append(Figure("slots", f"slot-attention init={init}: training step, {side} px, batch 4: peak",
                              peak, "MiB/image"))
    return out


def _inits(quick: bool) -> list[Figure]:
    from baselines.slots.clustering import kmeans, mean_shift
    from baselines.slots.method import COMMON_DEFAULTS

    sigma, epsilon = COMMON_DEFAULTS["sigma"], COMMON_DEFAULTS["epsilon"]
    out = []
    for side in (16, 32) if quick else (32, 64, 128, 256):
        features = torch.randn(8, side * side, 32, generator=torch.Generator().manual_seed(0))
        runs = {"kmeans M=10": lambda f=features: kmeans(f, 10)}
        for seeds in (20,) if quick else (10, 20, 40):
            runs[f"mean-shift {seeds} seeds"] = lambda f=features, s=seeds: mean_shift(f, s, sigma, epsilon)
        for name, fn in runs.items():
            start = time.perf_counter()
            fn()
            seconds = (time.perf_counter() - start) / len(features)
            out.append(Figure("slots", f"{name}, {side}x{side} px: time", seconds * 1e3, "ms/image"))
            peak = peak_bytes(fn) / len(features) / MIB
            out.append(Figure("slots", f"{name}, {side}x{side} px: peak", peak, "MiB/image"))
    return out


def run(quick: bool = False) -> list[Figure]:
    torch.set_num_threads(1)
    return _training(quick) + _inits(quick)
