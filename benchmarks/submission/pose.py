"""6D-pose predictions as a BOP challenge results CSV against `mvgen export bop`'s layout.

bop_toolkit's format (``docs/bop_challenge_2019.md``): a header ``scene_id,im_id,obj_id,score,R,t,time``
and one line per estimate; ``R`` the 9 entries of the object-to-camera rotation, row-major, and ``t``
the translation in millimetres, each space-separated; ``score`` a confidence, ``time`` seconds per
image (-1: not measured). ``scene_id``, ``im_id`` and ``obj_id`` are those `mvgen export bop` gives the
dataset's images (`generators.bop.bop_image_ids`, the same for any ``--split``): one scene per queried
object, so one CSV covers both test splits. Scored are the queried object of each target image of the
fixed evaluation episodes (`benchmarks.pose.episodes.eval_pose_batches`: the first K images of each
object's seeded order are its context, all others targets), one estimate each. The CSV carries no
fingerprint: `mvbench submit --fingerprint` names the data it was predicted on.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.pose.episodes import PoseIndex
from benchmarks.pose.evaluate import LABELS, per_image_errors, summarise_tasks
from benchmarks.registry import BenchmarkDataset
from benchmarks.sampling import eval_rng, pick_rows
from benchmarks.submission import Scored
from benchmarks.submission.checks import check_ids, finite_numbers, other_data, refuse
from benchmarks.task import TEST_SPLITS, options_of
from generators.bop import bop_image_ids
from generators.dataset import Dataset
from generators.errors import UsageError
from leaderboard.files import write_atomic

HEADER = ("scene_id", "im_id", "obj_id", "score", "R", "t", "time")
KEY = "(scene_id, im_id, obj_id)"


def eval_targets(index: PoseIndex, context: int) -> list[tuple[int, np.ndarray]]:
    """(task, target rows) in the order `eval_pose_batches` scores them: tasks by image count,
    each task's images drawn by ``eval_rng(task)``, the first K its context."""
    k = index.max_context(context)
    order = sorted(range(len(index)), key=lambda task: (len(index.tasks[task]), task))
    return [(task, pick_rows(index.tasks[task], k, len(index.tasks[task]) - k, eval_rng(task),
                             index.task_keys[task])[k:]) for task in order]


def _number(x: float) -> str:
    return repr(float(x))


class BopPredictions:
    name: ClassVar[str] = "bop19-csv"
    suffix: ClassVar[str] = ".csv"

    @staticmethod
    def write(task: Any, dataset: Dataset, path: Path) -> None:
        ids = bop_image_ids(dataset)
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(HEADER)
        for split in TEST_SPLITS:
            if split not in task.predictions:
                continue
            index = task.indexes[split]
            for t, rows in eval_targets(index, task.bench.eval_context):
                R, tr = task.predictions[split][t]
                for row, r, tt in zip(rows, R, tr, strict=True):
                    # mm: exact for float32 predictions (x * 1000 needs no rounding, / 1000 gives x back)
                    writer.writerow([*ids[(split, int(row))], 1, " ".join(map(_number, r.reshape(9))),
                                     " ".join(_number(1000.0 * v) for v in tt), -1])
        write_atomic(path, buf.getvalue())

    @staticmethod
    def score(path: Path, bench: BenchmarkDataset, dataset: Dataset, fingerprint: str | None) -> Scored:
        if not fingerprint:
            raise UsageError(f"{path}: a BOP CSV names no data; pass --fingerprint, the fingerprint of the "
                             "dataset the poses were predicted on")
        if not dataset.card.fingerprint.startswith(fingerprint):
            raise other_data(path, fingerprint, bench, dataset)
        estimates = _read(path)
        options = options_of(_pose_task(), bench)
        ids = bop_image_ids(dataset)
        splits = [s for s in TEST_SPLITS if s in dataset.splits]
        indexes, targets, expected = {}, {}, {}
        for s in splits:
            indexes[s] = PoseIndex(dataset, s, options.points, size=options.input_size)
            targets[s] = eval_targets(indexes[s], bench.eval_context)
            for _, rows in targets[s]:
                expected.update({ids[(s, int(r))]: (s, int(r)) for r in rows})
        check_ids(path, (e[0] for e in estimates), expected, KEY)
        poses = {key: (R, t) for key, R, t in estimates}
        metrics, per_category = {}, {}
        for s in splits:
            index, scored = indexes[s], []
            for task, rows in targets[s]:
                R = np.stack([poses[ids[(s, int(r))]][0] for r in rows])
                t = np.stack([poses[ids[(s, int(r))]][1] for r in rows])
                # the ground truth as the runner's batches hold it (float32), in float64
                R_gt = index.R[rows].astype(np.float32).astype(np.float64)
                t_gt = index.t[rows].astype(np.float32).astype(np.float64)
                scored.append((task, per_image_errors(index, task, R, t, R_gt, t_gt)))
            metrics[s], per_category[s] = summarise_tasks(index, scored)
        names = [m for m in bench.metrics if m in next(iter(metrics.values()))]
        info = {m: {"higher_is_better": HIGHER_IS_BETTER[m], "label": LABELS[m]} for m in names}
        return Scored(metrics, info, per_category=per_category,
                      not_rescored={"kp_l1": "the method's own keypoint-offset error: a pose file has no "
                                             "keypoints"})


def _pose_task() -> type:
    from benchmarks.pose.task import PoseTask

    return PoseTask


def _read(path: Path) -> list[tuple[tuple[int, int, int], np.ndarray, np.ndarray]]:
    """((scene_id, im_id, obj_id), R (3, 3), t (3,) in metres) of every line, in file order."""
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise refuse(path, "not a BOP results CSV (not UTF-8 text)") from None
    lines = list(csv.reader(io.StringIO(text)))
    if not lines or tuple(c.strip() for c in lines[0]) != HEADER:
        raise refuse(path, f"not a BOP results CSV: line 1 must be {','.join(HEADER)}")
    out = []
    for n, cells in enumerate(lines[1:], start=2):
        if not cells:
            continue
        if len(cells) != len(HEADER):
            raise refuse(path, f"line {n}: {len(cells)} fields, a BOP results line has {len(HEADER)}")
        try:
            key = tuple(int(c) for c in cells[:3])
        except ValueError:
            raise refuse(path, f"line {n}: scene_id, im_id and obj_id must be integers") from None
        finite_numbers(path, f"line {n} score", [cells[3]], 1)
        R = finite_numbers(path, f"line {n} R", cells[4].split(), 9)
        t = finite_numbers(path, f"line {n} t", cells[5].split(), 3)
        finite_numbers(path, f"line {n} time", [cells[6]], 1)
        out.append((key, np.asarray(R).reshape(3, 3), np.asarray(t) / 1000.0))
    return out
