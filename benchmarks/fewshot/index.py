"""An MCMS split as few-shot test objects (`protocol`) and as segmentation training images.

`FewShotIndex` reads the split's pose columns once, finds every image that shows each test object
(a queried object of the split; the training objects that fill held-out scenes are not test
objects), draws each object's queries and references (fixed: `protocol`), and decodes the images an
episode needs. Model points for ADD are the object's stored mesh (`benchmarks.pose.episodes`'
``MODEL_POINTS`` subsample), with its diameter and symmetry tag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baselines.sa6d.batches import FewShotEpisode, SegmentationBatch
from baselines.sa6d.clouds import xyz_map
from benchmarks.fewshot import protocol
from benchmarks.pose.episodes import ModelInfo, model_info
from benchmarks.sampling import eval_rng
from generators import media
from generators.dataset import Dataset
from generators.errors import UsageError

_COLUMNS = ("image", "depth", "mask", "K", "R", "t", "categories", "objects", "meshes", "symmetries",
            "diameters", "px_count_visib", "num_objects", "scene", "category", "object")


@dataclass(frozen=True)
class Draw:
    """One test object's fixed draw: rows and the object's slot in each."""

    queries: np.ndarray  # (Q,) rows, the object at slot 0
    references: np.ndarray  # (M,) rows
    reference_slots: np.ndarray  # (M,) the object's slot in each reference row
    available: int  # reference images it has (its images in scenes other than its queries')


class FewShotIndex:
    def __init__(self, dataset: Dataset, split: str, query_scenes: int = 1, max_queries: int = 0) -> None:
        missing = [c for c in _COLUMNS if c not in dataset.features]
        if missing:
            raise UsageError(f"{dataset.card.name} is not an MCMS-like dataset (no column {missing[0]!r})")
        table = dataset.read_table(split, list(_COLUMNS))
        self.dataset, self.split, n = dataset, split, table.num_rows
        self._image = table.column("image").combine_chunks().field("bytes")
        self._depth = table.column("depth").combine_chunks()
        self._mask = table.column("mask").combine_chunks().field("bytes")
        self.K = np.asarray(table.column("K").to_pylist(), np.float64).reshape(n, 3, 3)
        self.R = np.asarray(table.column("R").to_pylist(), np.float64).reshape(n, -1, 3, 3)
        self.t = np.asarray(table.column("t").to_pylist(), np.float64).reshape(n, -1, 3)
        self.scene = np.asarray(table.column("scene").to_pylist())
        categories = table.column("categories").to_pylist()
        instances = table.column("objects").to_pylist()
        visible = table.column("px_count_visib").to_pylist()
        counts = table.column("num_objects").to_pylist()
        meshes, symmetries = table.column("meshes").to_pylist(), table.column("symmetries").to_pylist()
        diameters = table.column("diameters").to_pylist()
        queried = list(zip(table.column("category").to_pylist(), table.column("object").to_pylist(),
                           strict=True))
        self.task_keys = sorted(set(queried))
        task_of = {key: i for i, key in enumerate(self.task_keys)}
        shows: list[list[tuple[int, int]]] = [[] for _ in self.task_keys]  # task -> (row, slot)
        self._model_args: dict[int, tuple[str, str, float]] = {}
        for row in range(n):
            for slot in range(counts[row]):
                task = task_of.get((categories[row][slot], instances[row][slot]))
                if task is not None and visible[row][slot] >= protocol.MIN_VISIBLE:
                    shows[task].append((row, slot))
                    self._model_args.setdefault(task, (meshes[row][slot], symmetries[row][slot],
                                                       float(diameters[row][slot])))
        self.query_scenes, self.max_queries = query_scenes, max_queries
        self._shows = [np.asarray(s, np.int64).reshape(-1, 2) for s in shows]
        self._models: dict[int, ModelInfo] = {}
        first = dataset.get(split, 0, ["image"])["image"]
        self.size = (first.shape[1], first.shape[0])

    def __len__(self) -> int:
        return len(self.task_keys)

    def _queries(self, task: int) -> tuple[np.ndarray, np.ndarray]:
        """(query rows, reference candidates as (row, slot)) of ``task``."""
        shows = self._shows[task]
        own = shows[shows[:, 1] == 0, 0]
        scenes = np.unique(self.scene[own])
        rng = eval_rng(task)
        picked = rng.choice(scenes, min(self.query_scenes, len(scenes)), replace=False)
        queries = own[np.isin(self.scene[own], picked)]
        if self.max_queries:  # e.g. FewSOL's one query per object
            queries = rng.permutation(queries)[:self.max_queries]
        queries = np.sort(queries)
        return queries, shows[~np.isin(self.scene[shows[:, 0]], picked)]

    def available(self, task: int) -> int:
        """Reference images ``task`` has (its images outside its query scenes)."""
        return len(self._queries(task)[1])

    def draw(self, task: int, references: int, selection: str, seed: int = 0) -> Draw:
        """``task``'s queries (fixed: the split's test set) and ``references`` of its other images,
        drawn by the run's ``seed`` (seed 0 is the draw every record before 2026-12-25 was made on)."""
        queries, candidates = self._queries(task)
        if references > len(candidates):
            category, instance = self.task_keys[task]
            raise UsageError(
                f"references={references}: object {category}/{instance} of {self.split} has "
                f"{len(candidates)} images outside its query scenes (every object here has at least "
                f"{min(self.available(t) for t in range(len(self)))})")
        rows, slots = candidates[:, 0], candidates[:, 1]
        directions = protocol.viewpoints(self.R[rows, slots], self.t[rows, slots])
        # apart from the query draw; a seed > 0 its own stream, seed 0 the one it always was
        rng = eval_rng(task, (protocol.DEFAULT_REFERENCES, references) + ((seed,) if seed else ()))
        chosen = protocol.draw_references(candidates, directions, references, selection, rng)
        return Draw(queries, rows[chosen], slots[chosen], len(candidates))

    def decoded(self, row: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Row ``row``'s RGB (uint8), depth (metres) and label map."""
        return (media.decode_png(self._image[row].as_py()),
                media.decode_exr(self._depth[row].as_py(), ("Y",)).astype(np.float32),
                media.decode_png(self._mask[row].as_py()))

    def episode(self, task: int, draw: Draw, masks: bool = False) -> FewShotEpisode:
        """``task``'s episode; ``masks``: with the object's true visible masks (the GT-mask setting)."""
        refs = [self.decoded(int(r)) for r in draw.references]
        queries = [self.decoded(int(r)) for r in draw.queries]
        rows, slots = draw.references, draw.reference_slots
        truth = {}
        if masks:  # label maps hold slot + 1; a query shows the object at slot 0
            truth = {"ref_masks": np.stack([r[2] == s + 1 for r, s in zip(refs, slots, strict=True)]),
                     "query_masks": np.stack([q[2] == 1 for q in queries])}
        return FewShotEpisode(
            ref_rgb=np.stack([r[0] for r in refs]), ref_depth=np.stack([r[1] for r in refs]),
            ref_K=self.K[rows], ref_R=self.R[rows, slots], ref_t=self.t[rows, slots],
            query_rgb=np.stack([q[0] for q in queries]), query_depth=np.stack([q[1] for q in queries]),
            query_K=self.K[draw.queries], diameter=self.model(task).diameter, **truth)

    def model(self, task: int) -> ModelInfo:
        if task not in self._models:
            self._models[task] = model_info(self.dataset, *self._model_args[task])
        return self._models[task]

    def segmentation_batch(self, rows: np.ndarray) -> SegmentationBatch:
        """The images ``rows`` with their label maps (training the base segmentor)."""
        import torch

        rgb, xyz, labels, valid = [], [], [], []
        for row in rows:
            image, depth, mask = self.decoded(int(row))
            rgb.append(image.transpose(2, 0, 1).astype(np.float32) / 255)
            xyz.append(xyz_map(depth, self.K[row]))
            labels.append(mask.astype(np.int64))
            valid.append(depth > 0)
        return SegmentationBatch(*(torch.from_numpy(np.stack(a)) for a in (rgb, xyz, labels, valid)))
