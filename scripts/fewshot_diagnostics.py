"""Where SA6D's segmentation loses the object, from a few-shot record's cached base segmentor, on one
split's fixed episodes (the run's own reference draws and queries):

- references: how often the reprojected centre lands on a segment at all, and the IoU of that
  positive segment with the object's true visible mask;
- queries: the IoU with the true mask of the segment SA6D picks (the most similar to r* under the
  adapted copy), of the best segment the base segmentor offers (what a perfect choice would get),
  and how often the pick is that best one;
- the base segmentor's number of segments per query beside the true number of instances.

    .venv/bin/python scripts/fewshot_diagnostics.py runs/chapter5/sa6d/fewshot-pbr-small/seed-0.json \
        [--split test_cc] [--objects 10] [--positive nearest]

A pick whose IoU is far below the best segment's is the adaptation's or the matching's loss; a best
segment far below 1 is the base segmentor's (under- or over-segmentation).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

from baselines.api import TaskSpec
from baselines.sa6d import adaptation
from baselines.sa6d.method import SA6D
from benchmarks.fewshot import segmentor_cache
from benchmarks.fewshot.index import FewShotIndex
from benchmarks.fewshot.task import FewShotTask
from benchmarks.registry import DATASETS
from benchmarks.runner import ensure_dataset
from benchmarks.task import options_of
from leaderboard.records import load_record


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    union = (a | b).sum()
    return float((a & b).sum() / union) if union else 0.0


def _ious(segments: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """IoU of every segment id 0..C-1 of ``segments`` with the bool mask ``truth``."""
    return np.array([_iou(segments == c, truth) for c in range(int(segments.max()) + 1)])


def diagnose(record_path: Path, split: str, objects: int = 0, positive: str | None = None
             ) -> dict[str, float]:
    record = load_record(record_path)
    if record.method != "sa6d":
        raise SystemExit(f"{record_path}: not an sa6d record ({record.method})")
    bench = DATASETS.get(record.dataset)
    key = record.config.get("segmentor_fingerprint")
    state = segmentor_cache.load(key) if key else None
    if state is None:
        raise SystemExit(f"{record_path}: its base segmentor {key} is not in the cache")
    data = ensure_dataset(DATASETS.get(record.eval_dataset["dataset"]) if record.eval_dataset else bench,
                          record.preset, log=lambda m: None)
    options = options_of(FewShotTask, bench)
    index = FewShotIndex(data, split, options.query_scenes, options.max_queries)
    hparams = {k: v for k, v in record.config.items() if k in SA6D.defaults}
    if positive:
        hparams["positive"] = positive
    w, h = index.size
    method = SA6D(TaskSpec((3, h, w), 12, "vector"), hparams, record.seed)
    method.net.load_state_dict(state)
    tasks = range(len(index)) if not objects else np.linspace(0, len(index) - 1, objects).astype(int)
    found, ref_iou, pick_iou, best_iou, is_best, counts, truths = [], [], [], [], [], [], []
    for task in tasks:
        draw = index.draw(int(task), min(record.config["references"], index.available(int(task))),
                          record.config["selection"], record.seed)
        episode = index.episode(int(task), draw, masks=True)
        segments, positive, adapted, result = method.adapt_to(episode)
        found.extend(positive >= 0)
        ref_iou.extend(_iou(s == p, m) if p >= 0 else 0.0
                       for s, p, m in zip(segments, positive, episode.ref_masks, strict=True))
        for i, row in enumerate(draw.queries):
            seg, chosen, _ = method.query_choice(episode, i, adapted, result.target)
            scores = _ious(seg, episode.query_masks[i])
            pick_iou.append(scores[chosen] if chosen >= 0 else 0.0)
            best_iou.append(scores.max())
            is_best.append(chosen == int(scores.argmax()))
            counts.append(int(seg.max()) + 1)
            truths.append(len(np.unique(index.decoded(int(row))[2])))  # instances with the background
    return {"objects": len(tasks), "references": len(found), "queries": len(pick_iou),
            "reference centre on a segment": float(np.mean(found)),
            "reference positive IoU": float(np.mean(ref_iou)),
            "reference positive IoU > 0.5": float(np.mean(np.asarray(ref_iou) > 0.5)),
            "query pick IoU": float(np.mean(pick_iou)),
            "query pick IoU > 0.5": float(np.mean(np.asarray(pick_iou) > 0.5)),
            "query best-segment IoU": float(np.mean(best_iou)),
            "query best-segment IoU > 0.5": float(np.mean(np.asarray(best_iou) > 0.5)),
            "query pick is the best segment": float(np.mean(is_best)),
            "query segments (mean)": float(np.mean(counts)),
            "query true instances incl. background (mean)": float(np.mean(truths))}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("record", type=Path)
    parser.add_argument("--split", default="test_ic", choices=("val_ic", "test_ic", "test_cc"))
    parser.add_argument("--objects", type=int, default=0, help="objects spread over the split (0: all)")
    parser.add_argument("--positive", choices=adaptation.POSITIVE_RULES,
                        help="the references' positive-segment rule instead of the record's")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    for name, value in diagnose(args.record, args.split, args.objects, args.positive).items():
        print(f"{name}: {value:.3f}" if isinstance(value, float) else f"{name}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
