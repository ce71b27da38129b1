"""Choose mean-shift's bandwidth sigma and merge radius epsilon by the thesis' rule (Sec. 6.4.3).

The thesis gives no values, only the rule: with the network as initialised, before any training,
the number of slots mean-shift finds should vary between 1 and 20 from image to image and never sit
at either end. This script builds a host's encoder at its initialisation (seed ``--seed``), takes
its per-pixel features of ``--images`` training images of a benchmark dataset, runs mean-shift
(``seeds`` = 20) for every (sigma, epsilon) of a grid, and prints the distribution of slot counts.
A pair qualifies when at most ``--end-share`` of the images sit at 1 or at 20 slots; of those it
picks the one whose counts spread widest (standard deviation), the rule's "varying".

    .venv/bin/python scripts/slots_meanshift_bandwidth.py --dataset dsprites --preset small [--method iodine]
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np
import torch

from baselines.api import TaskSpec
from baselines.slots.clustering import mean_shift
from benchmarks.discovery.images import SplitImages
from benchmarks.discovery.task import DiscoveryTask
from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import ensure_dataset
from benchmarks.task import options_of
from generators.registry import resolve

SIGMAS = (0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.75, 1.0)
EPSILONS = (0.05, 0.1, 0.2, 0.3, 0.5, 1.0)


def counts_at_init(method: str, dataset: str, preset: str, images: int, seed: int) -> dict:
    bench = DATASETS.get(dataset)
    size = options_of(DiscoveryTask, bench).input_size
    data = SplitImages.load(ensure_dataset(bench, preset), "train", size)
    torch.manual_seed(seed)
    cls = resolve(METHODS.get(method).ref)
    model = cls(TaskSpec(tuple(data.images.shape[1:]), 0), {"init": "meanshift"})
    rows = np.arange(min(images, len(data)))
    with torch.no_grad():
        features = torch.cat([model.net.encoder(data.batch(r) * 2 - 1)
                              for r in np.array_split(rows, max(1, len(rows) // 16))])
    seeds = model.hparams["seeds"]
    out = {}
    for sigma, epsilon in itertools.product(SIGMAS, EPSILONS):
        torch.manual_seed(seed)
        _, valid = mean_shift(features, seeds, sigma, epsilon)
        out[sigma, epsilon] = valid.sum(1).numpy()
    return {"seeds": seeds, "counts": out, "feature_std": float(features.std())}


def choose(counts: dict, seeds: int, end_share: float) -> tuple[float, float] | None:
    ok = {k: c for k, c in counts.items()
          if (c == 1).mean() <= end_share and (c == seeds).mean() <= end_share}
    return max(ok, key=lambda k: (ok[k].std(), -abs(ok[k].mean() - seeds / 2))) if ok else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="dsprites")
    parser.add_argument("--preset", default="small")
    parser.add_argument("--method", default="slot-attention")
    parser.add_argument("--images", type=int, default=128)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--end-share", type=float, default=0.05)
    args = parser.parse_args()
    torch.set_num_threads(1)
    found = counts_at_init(args.method, args.dataset, args.preset, args.images, args.seed)
    seeds = found["seeds"]
    print(f"{args.method} at initialisation, {args.dataset} {args.preset}, {args.images} train images, "
          f"feature std {found['feature_std']:.3f}; slot counts (min / mean / max, share at 1, at {seeds}):")
    for (sigma, epsilon), c in found["counts"].items():
        print(f"  sigma {sigma:<5} epsilon {epsilon:<5} {c.min():>2} / {c.mean():5.2f} / {c.max():>2}   "
              f"{(c == 1).mean():4.2f} {(c == seeds).mean():4.2f}")
    picked = choose(found["counts"], seeds, args.end_share)
    print("chosen:", "none qualifies" if picked is None else f"sigma={picked[0]} epsilon={picked[1]}")


if __name__ == "__main__":
    main()
