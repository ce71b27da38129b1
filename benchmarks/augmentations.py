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
  exactly as the recipe builds it (`azimuth_elevation_axes`).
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
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from baselines.augment import DataAugmentation
from benchmarks.episodes import DomainRandomization, Episode, Hook, RotationTaskAugmentation, TaskAugmentation
from generators.errors import UsageError

FLAGS = ("da", "ta", "mr", "dr")
DA_STREAM = 1  # spawn key of DA's torch generator within a training step's stream
# The thesis redraws backgrounds every 2,000 of 500,000 iterations: 250 backgrounds per image and run.
THESIS_DR_EVERY, THESIS_STEPS = 2000, 500_000


def dr_every(steps: int) -> int:
    """DR's period for a run of ``steps``: the thesis' ratio (2k of 500k), so that a short run redraws
    its backgrounds as often per run (250 times) as the thesis' did; at least every step."""
    return max(1, round(steps * THESIS_DR_EVERY / THESIS_STEPS))


@dataclass(frozen=True)
class DataAugmentationHook:
    """`baselines.augment.DataAugmentation` on an episode's context and target images, with a torch
    generator seeded by (seed, step); pixel-position labels follow their images."""

    augment: DataAugmentation
    seed: int
    positions: bool = False

    def __call__(self, episode: Episode, rng: np.random.Generator, step: int) -> None:
        state = np.random.SeedSequence(self.seed, spawn_key=(step, DA_STREAM)).generate_state(2, np.uint32)
        generator = torch.Generator().manual_seed(int(state[0]) << 32 | int(state[1]))
        sets = [torch.from_numpy(np.ascontiguousarray(getattr(episode, n), np.float32))
                for n in ("context_x", "target_x")]
        shapes = [s.shape for s in sets]
        images, maps = self.augment(torch.cat([s.flatten(0, 1) for s in sets]), generator)
        split = shapes[0][0] * shapes[0][1]
        episode.context_x = images[:split].reshape(shapes[0]).numpy()
        episode.target_x = images[split:].reshape(shapes[1]).numpy()
        if self.positions:
            height, width = shapes[0][-2:]
            labels = torch.cat([torch.from_numpy(np.asarray(episode.context_y, np.float32)).flatten(0, 1),
                                torch.from_numpy(np.asarray(episode.target_y, np.float32)).flatten(0, 1)])
            moved = maps.apply(labels, width, height).numpy()
            episode.context_y = moved[:split].reshape(episode.context_y.shape)
            episode.target_y = moved[split:].reshape(episode.target_y.shape)


def azimuth_elevation_axes() -> tuple[np.ndarray, np.ndarray]:
    """Camera-frame axes (elevation, azimuth) of ShapeNet2D's label rotation.

    The recipe's label is R(a, e) = C(e) rot_z(a) C(0)^T, with C(e) the studio camera's rotation at
    elevation e, and C(e) = C(0) rot_y(e); so R(a + da, e + de) = A(de) R(a, e) B(da), where A turns
    by de about C(0) y and B by da about C(0) z (tests check this against the recipe itself).
    """
    from generators.datasets import turntable

    c0 = turntable.camera(64, turntable.DISTANCE, 0.0).world_to_camera[:3, :3]
    return c0 @ np.array([0.0, 1.0, 0.0]), c0 @ np.array([0.0, 0.0, 1.0])


def _shapenet2d_ta() -> Hook:
    elevation_axis, azimuth_axis = azimuth_elevation_axes()
    return RotationTaskAugmentation(
        pre_axis=tuple(elevation_axis), pre_angles=tuple(np.radians(np.arange(-5, 11))),
        post_axis=tuple(azimuth_axis), post_angles=tuple(np.radians(np.arange(-10, 21))))


def _pascal_ta() -> Hook:
    from generators.datasets.pascal1d import LABEL_RANGE

    return TaskAugmentation(tuple((f * LABEL_RANGE,) for f in (0.0, 0.25, 0.5, 0.75)), period=LABEL_RANGE)


@dataclass(frozen=True)
class DatasetAugmentations:
    """What each flag means on one benchmark dataset; None where the flag does not apply."""

    da: DataAugmentation | None = None
    positions: bool = False  # the label is a pixel position, moved by DA
    ta: Callable[[], Hook] | None = None
    mr_beta: float | None = None
    dr_input: str | None = None  # the RGBA object-layer column DR composites onto backgrounds

    def available(self) -> list[str]:
        return [f for f, v in zip(FLAGS, (self.da, self.ta, self.mr_beta, self.dr_input), strict=True)
                if v is not None]


AUGMENTATIONS: dict[str, DatasetAugmentations] = {
    "distractor": DatasetAugmentations(
        da=DataAugmentation(crop_and_pad=False), positions=True,
        ta=lambda: TaskAugmentation(tuple(itertools.product(range(17), repeat=2)))),
    "pascal1d": DatasetAugmentations(da=DataAugmentation(), ta=_pascal_ta, mr_beta=1e-4),
    "shapenet1d": DatasetAugmentations(
        da=DataAugmentation(),
        ta=lambda: TaskAugmentation(tuple((0.125 * i,) for i in range(17)), period=2 * math.pi),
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


@dataclass(frozen=True)
class Plan:
    """The resolved augmentations of one run."""

    train_inputs: tuple[str, ...]  # the image columns training batches read
    hooks: tuple[Hook, ...]
    hparams: dict[str, Any] = field(default_factory=dict)  # what the flags set (mr_beta)
    config: dict[str, Any] = field(default_factory=dict)  # what the record stores


def plan(dataset: str, inputs: tuple[str, ...], flags: dict[str, bool], seed: int, steps: int,
         method_defaults: dict[str, Any], overrides: dict[str, Any]) -> Plan:
    """The training inputs, hooks, hyperparameters and record entries that ``flags`` ask for."""
    entry = check(dataset, flags)
    config: dict[str, Any] = {f: bool(flags.get(f)) for f in FLAGS}
    hooks: list[Hook] = []
    hparams: dict[str, Any] = {}
    train_inputs = inputs
    if flags.get("dr"):
        config["dr_every"] = dr_every(steps)
        hooks.append(DomainRandomization(every=config["dr_every"], seed=seed))
        train_inputs = (entry.dr_input,)
    if flags.get("da"):
        hooks.append(DataAugmentationHook(entry.da, seed, entry.positions))
    if flags.get("ta"):
        hooks.append(entry.ta())
    if flags.get("mr"):
        if "mr_beta" not in method_defaults:
            raise UsageError("--mr: this method has no meta-regularisation (no mr_beta hyperparameter)")
        if "mr_beta" in overrides:
            raise UsageError("--mr sets mr_beta; pass either --mr or --hparam mr_beta=..., not both")
        hparams["mr_beta"] = entry.mr_beta
    return Plan(tuple(train_inputs), tuple(hooks), hparams, config)
