"""The slot hosts (issue #28): training images/s of Slot Attention and IODINE with each init, and
the clustering inits' own cost against image size and mean-shift seeds.

Training: random 64x64 images in batches of 16 (the discovery kind's batch), K = 5, the hosts'
default widths, one torch thread (the kind's default); one untimed step first; forward, loss,
backward and optimiser step. The init's own cost: `kmeans` (M = 2K = 10) and `mean_shift` (sigma
and epsilon the hosts' defaults) over the 32-d per-pixel features of an H x H image, seconds per
image in batches of 8, and the bytes the forward allocates per image (the torch profiler's sum of
allocations: an upper bound of the peak, which the CPU allocator does not report), for H = 32, 64,
128 and 10, 20, 40 seeds.
"""

from __future__ import annotations

import time

import torch

from benchmarks.perf import Figure

INITS = {"slot-attention": ("random", "kmeans", "kmeans-direct", "kmeans-shared", "pw", "meanshift",
                            "meanshift-direct"),
         "iodine": ("random", "kmeans", "kmeans-shared", "pw", "meanshift")}


def _allocated(fn) -> int:
    from torch.profiler import ProfilerActivity, profile

    with profile(activities=[ProfilerActivity.CPU], profile_memory=True) as prof:
        fn()
    return sum(max(0, e.self_cpu_memory_usage) for e in prof.key_averages())


def run(quick: bool = False) -> list[Figure]:
    from baselines.api import DiscoveryBatch, TaskSpec
    from baselines.slots.clustering import kmeans, mean_shift
    from baselines.slots.method import COMMON_DEFAULTS
    from benchmarks.registry import METHODS
    from generators.registry import resolve

    torch.set_num_threads(1)
    out = []
    steps = 1 if quick else 3
    images = torch.rand(16, 3, 64, 64, generator=torch.Generator().manual_seed(0))
    for method, inits in INITS.items():
        cls = resolve(METHODS.get(method).ref)
        for init in inits[:2] if quick else inits:
            torch.manual_seed(0)
            model = cls(TaskSpec((3, 64, 64), 0), {"init": init})
            model.train_step(DiscoveryBatch(images))
            start = time.perf_counter()
            for _ in range(steps):
                model.train_step(DiscoveryBatch(images))
            rate = steps * len(images) / (time.perf_counter() - start)
            out.append(Figure("slots", f"{method} init={init}: training, 64 px, batch 16", rate, "images/s"))
    sigma, epsilon = COMMON_DEFAULTS["sigma"], COMMON_DEFAULTS["epsilon"]
    for side in (32, 64) if quick else (32, 64, 128):
        features = torch.randn(8, side * side, 32, generator=torch.Generator().manual_seed(0))
        runs = {"kmeans M=10": lambda f=features: kmeans(f, 10)}
        for seeds in (20,) if quick else (10, 20, 40):
            runs[f"mean-shift {seeds} seeds"] = lambda f=features, s=seeds: mean_shift(f, s, sigma, epsilon)
        for name, fn in runs.items():
            start = time.perf_counter()
            fn()
            seconds = (time.perf_counter() - start) / len(features)
            out.append(Figure("slots", f"{name}, {side}x{side} px: time", seconds * 1e3, "ms/image"))
            out.append(Figure("slots", f"{name}, {side}x{side} px: allocated",
                              _allocated(fn) / len(features) / 2**20, "MiB/image"))
    return out
