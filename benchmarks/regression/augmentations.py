"""The augmentations of the thesis' chapter 3 per benchmark dataset: what ``--da``, ``--ta``, ``--mr``
and ``--dr`` of ``mvbench run`` do, and where they apply (Sec. 3.3.3 and the appendix).

- ``--da`` (data augmentation, `baselines.augment`): Affine and Dropout everywhere, CropAndPad on the
  pose sets, gamma contrast, brightness and blur on ShapeNet2D. Distractor's labels (pixel centres)
  move with the image. Training batches only, context and target images alike.
- ``--ta`` (task augmentation): one label offset per task, drawn from the thesis' discrete set and
  added to its context and target labels. Distractor {0, 1, ..., 16}^2 pixels (each coordinate on
  its own; no wrap: the shifted frame is a new task, not a wrapped image); ShapeNet1D
  {0, 0.125, ..., 2} rad, wrapped at 2 pi; Pascal1D {0, 0.25, 0.5, 0.75} of a turn, i.e. {0, 2.5, 5,
  7.5} on its [0, 10) label, wrapped at 10 (the thesis' code adds the set to labels in [0, 1) and
  wraps at 1 before scaling by 10); ShapeNet2D azimuth {-10, -9, ..., 20} degrees and elevation
  {-5, -4, ..., 10} degrees (the thesis' best variant, TA_azi+ele), applied to the quaternion label
  exactly as the recipe builds it (the axes of its label frame, from the dataset card).
- ``--mr`` (meta-regularisation): sets the method's ``mr_beta`` to the thesis' beta, 1e-4 on
  Pascal1D and 1e-7 on ShapeNet1D/2D. The thesis gives none for Distractor, so it does not apply
  there (``--hparam mr_beta=...`` still works anywhere the method has MR).
- ``--dr`` (domain randomisation, ShapeNet2D only): training images are the stored object layers
  (``object_rgba``) composited on backgrounds redrawn every `dr_every(steps)` steps; evaluation
  keeps the stored images, as in the thesis.

Batches are functions of (seed, step) with every flag, so ``--resume`` stays exact. Hooks run in
the order DR, DA, TA: a composite is augmented as one image, and TA shifts the labels of the
augmented images.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from baselines.augment import DataAugmentation
from benchmarks.regression.episodes import Hook
from benchmarks.regression.hooks import (
    DataAugmentationHook,
    DomainRandomization,
    RotationTaskAugmentation,
    TaskAugmentation,
)
from benchmarks.task import STUDY_FLAGS as FLAGS
from benchmarks.task import Plan
from generators.errors import UsageError

# The thesis redraws backgrounds every 2,000 of 500,000 iterations: 250 backgrounds per image and run.
THESIS_DR_EVERY, THESIS_STEPS = 2000, 500_000


def dr_every(steps: int) -> int:
    """DR's period for a run of ``steps``: the thesis' ratio (2k of 500k), so that a short run redraws
    its backgrounds as often per run (250 times) as the thesis' did; at least every step."""
    return max(1, round(steps * THESIS_DR_EVERY / THESIS_STEPS))


def _shapenet2d_ta(conventions: dict[str, Any]) -> Hook:
    """The recipe's label is R(a, e) = C(e) rot_z(a) C(0)^T, with C(e) the studio camera's rotation at
    elevation e, so R(a + da, e + de) = A(de) R(a, e) B(da): A turns by de about the card's
    ``elevation_axis``, B by da about its ``azimuth_axis`` (camera frame; tests check this against
    the recipe itself)."""
    return RotationTaskAugmentation(
        pre_axis=tuple(conventions["elevation_axis"]), pre_angles=tuple(np.radians(np.arange(-5, 11))),
        post_axis=tuple(conventions["azimuth_axis"]), post_angles=tuple(np.radians(np.arange(-10, 21))))


def _pascal_ta(conventions: dict[str, Any]) -> Hook:
    period = float(conventions["period"])
    return TaskAugmentation(tuple((f * period,) for f in (0.0, 0.25, 0.5, 0.75)), period=period)


@dataclass(frozen=True)
class DatasetAugmentations:
    """What each flag means on one benchmark dataset; None where the flag does not apply."""

    da: DataAugmentation | None = None
    positions: bool = False  # the label is a pixel position, moved by DA
    ta: Callable[[dict[str, Any]], Hook] | None = None  # from the card's conventions of the label
    mr_beta: float | None = None
    dr_input: str | None = None  # the RGBA object-layer column DR composites onto backgrounds

    def available(self) -> list[str]:
        return [f for f, v in zip(FLAGS, (self.da, self.ta, self.mr_beta, self.dr_input), strict=True)
                if v is not None]


AUGMENTATIONS: dict[str, DatasetAugmentations] = {
    "distractor": DatasetAugmentations(
        da=DataAugmentation(crop_and_pad=False), positions=True,
        ta=lambda _: TaskAugmentation(tuple(itertools.product(range(17), repeat=2)))),
    "pascal1d": DatasetAugmentations(da=DataAugmentation(), ta=_pascal_ta, mr_beta=1e-4),
    "shapenet1d": DatasetAugmentations(
        da=DataAugmentation(),
        ta=lambda _: TaskAugmentation(tuple((0.125 * i,) for i in range(17)), period=2 * math.pi),
        mr_beta=1e-7),
    "shapenet2d": DatasetAugmentations(
        da=DataAugmentation(photometric=True), ta=_shapenet2d_ta, mr_beta=1e-7, dr_input="object_rgba"),
}


def check(dataset: str, flags: dict[str, bool]) -> DatasetAugmentations:
    """The dataset's augmentations; a UsageError for a flag that does not apply to it."""
    entry = AUGMENTATIONS.get(dataset, DatasetAugmentations())
    for flag in FLAGS:
        if flags.get(flag) and flag not in entry.available():
            has = ", ".join(f"--{f}" for f in entry.available()) or "none"
            raise UsageError(f"--{flag} does not apply to dataset {dataset!r} (it has: {has})")
    return entry


def plan(dataset: str, flags: dict[str, bool], steps: int, method_defaults: dict[str, Any],
         overrides: dict[str, Any]) -> Plan:
    """The flags checked against the dataset, the hyperparameters they set (mr_beta) and what the
    record's config says of them; nothing is read."""
    entry = check(dataset, flags)
    config: dict[str, Any] = {f: bool(flags.get(f)) for f in FLAGS}
    hparams: dict[str, Any] = {}
    if flags.get("dr"):
        config["dr_every"] = dr_every(steps)
    if flags.get("mr"):
        if "mr_beta" not in method_defaults:
            raise UsageError("--mr: this method has no meta-regularisation (no mr_beta hyperparameter)")
        if "mr_beta" in overrides:
            raise UsageError("--mr sets mr_beta; pass either --mr or --hparam mr_beta=..., not both")
        hparams["mr_beta"] = entry.mr_beta
    return Plan({f: bool(flags.get(f)) for f in FLAGS}, hparams, config)


def train_inputs(dataset: str, inputs: tuple[str, ...], plan: Plan) -> tuple[str, ...]:
    """The input columns training batches read: DR's object layers in place of the images."""
    entry = check(dataset, plan.flags)
    return (entry.dr_input,) if plan.flags.get("dr") else inputs


def hooks(dataset: str, plan: Plan, seed: int, conventions: dict[str, Any]) -> tuple[Hook, ...]:
    """The training-batch hooks of a run, in the order DR, DA, TA; ``conventions``: the card's
    conventions of the label column (`generators.card.DatasetCard.labels`), which TA reads."""
    entry = check(dataset, plan.flags)
    out: list[Hook] = []
    if plan.flags.get("dr"):
        out.append(DomainRandomization(every=plan.config["dr_every"], seed=seed))
    if plan.flags.get("da"):
        out.append(DataAugmentationHook(entry.da, seed, entry.positions))
    if plan.flags.get("ta"):
        out.append(entry.ta(conventions))
    return tuple(out)
