"""The inputs and outputs of the few-shot pose methods (the ``fewshot-pose`` kind).

Kept beside the methods until the kind's batch types join `baselines.api`: a training batch of
segmentation images (`SegmentationBatch`), an evaluation episode of one test object
(`FewShotEpisode`: M posed references, Q queries) and the prediction (`FewShotPrediction`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import torch
from torch import Tensor

STAGES = ("segmentation", "adaptation", "registration", "refinement")  # the latency breakdown


@dataclass
class SegmentationBatch:
    """B training images with their instance label maps (the base segmentor's metric loss). A batch
    with B = 0 and ``pretrained`` set carries a cached segmentor instead (`benchmarks.fewshot`)."""

    rgb: Tensor  # (B, 3, H, W) float32 in [0, 1]
    xyz: Tensor  # (B, 3, H, W) float32 camera-frame points, metres (0 where no depth)
    labels: Tensor  # (B, H, W) int64 instance ids, 0 background
    valid: Tensor  # (B, H, W) bool: depth > 0
    pretrained: dict | None = None  # a cached segmentor state_dict, loaded instead of a step

    def to(self, device: torch.device | str) -> SegmentationBatch:
        return SegmentationBatch(self.rgb.to(device), self.xyz.to(device), self.labels.to(device),
                                 self.valid.to(device), self.pretrained)


@dataclass
class FewShotEpisode:
    """One test object: M posed RGB-D references (the pose only: no mask, mesh or diameter) and Q
    query images of other scenes (numpy; geometry runs in numpy and Open3D)."""

    ref_rgb: np.ndarray  # (M, H, W, 3) uint8
    ref_depth: np.ndarray  # (M, H, W) float32 metres, 0: no depth
    ref_K: np.ndarray  # (M, 3, 3)
    ref_R: np.ndarray  # (M, 3, 3) object to camera
    ref_t: np.ndarray  # (M, 3)
    query_rgb: np.ndarray  # (Q, H, W, 3) uint8
    query_depth: np.ndarray  # (Q, H, W)
    query_K: np.ndarray  # (Q, 3, 3)
    # the true diameter, metres: read only by the Gen6D-like baseline with diameter=gt, as Gen6D
    # must be given it; SA6D estimates its own from the references
    diameter: float
    # the object's true visible masks, (M, H, W) and (Q, H, W) bool: only in the thesis' GT-mask
    # setting (SA6D's ``masks=gt``, Table 5.1), None in the protocol proper
    ref_masks: np.ndarray | None = None
    query_masks: np.ndarray | None = None

    def __post_init__(self) -> None:
        m, q = len(self.ref_rgb), len(self.query_rgb)
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray) and len(value) != (m if f.name.startswith("ref") else q):
                raise ValueError(f"FewShotEpisode.{f.name} has {len(value)} entries, expected "
                                 f"{m if f.name.startswith('ref') else q}")


@dataclass
class FewShotPrediction:
    """The poses of an episode's queries, with what the analyses read."""

    R: np.ndarray  # (Q, 3, 3)
    t: np.ndarray  # (Q, 3)
    seconds: dict[str, np.ndarray]  # stage (`STAGES`) -> (Q,) seconds per query
    segments: np.ndarray | None = None  # (Q, H, W) int base-segmentor instances, -1 no depth (None: none)
    confidence: np.ndarray | None = None  # (Q,) top-1 / top-2 similarity ratio of the query segment
