"""The chapter-3 augmentations per dataset: TA offsets from the thesis' sets (wrapped where periodic),
ShapeNet2D's TA against the recipe's own geometry, DA labels following their images, flag checks."""

import math

import numpy as np
import pytest
import torch

from benchmarks.registry import DATASETS
from benchmarks.regression import augmentations
from benchmarks.regression.augmentations import AUGMENTATIONS, check, dr_every
from benchmarks.regression.episodes import Episode
from benchmarks.regression.hooks import DataAugmentationHook, DomainRandomization, TaskAugmentation
from benchmarks.task import STUDY_FLAGS
from generators import rotations
from generators.datasets import turntable
from generators.errors import UsageError
from tests.baselines.test_augment import blob_centre, blobs


def _episode(context_y, target_y, image=(1, 4, 4)):
    b, k, _ = context_y.shape
    t = target_y.shape[1]
    return Episode(np.zeros((b, k, *image), np.float32), context_y.astype(np.float32),
                   np.zeros((b, t, *image), np.float32), target_y.astype(np.float32))


def _conventions(dataset: str) -> dict:
    """The card's conventions of the dataset's label, as its recipe writes them."""
    from generators.cli_support import recipe_class

    bench = DATASETS.get(dataset)
    recipe = recipe_class(bench.recipe)()
    return recipe.label_conventions(recipe.Config.preset("tiny", **bench.config)).get(bench.label, {})


def _offsets(dataset, y, tasks=400, samples=3, seed=0):
    """Per-task offsets TA adds to labels all equal to ``y`` (context and target must agree)."""
    labels = np.full((tasks, samples, len(y)), y, np.float32)
    ep = _episode(labels[:, :2], labels[:, 2:])
    AUGMENTATIONS[dataset].ta(_conventions(dataset))(ep, np.random.default_rng(seed), 0)
    both = np.concatenate([ep.context_y, ep.target_y], 1)
    assert np.all(both == both[:, :1])  # one offset per task, context and target alike
    return both[:, 0] - np.asarray(y, np.float32)


def test_distractor_offsets_are_the_grid_0_to_16_squared_without_wrap():
    shift = _offsets("distractor", [120.0, 3.0], tasks=2000)
    assert set(np.unique(shift).tolist()) == set(range(17))
    assert len({tuple(s) for s in shift}) > 200  # the coordinates are drawn independently (289 pairs)
    assert shift.max() == 16  # 120 + 16 is kept: no wrap at the image side


def test_shapenet1d_offsets_are_eighths_of_a_radian_up_to_2_wrapped_at_two_pi():
    y = 2 * math.pi - 0.05
    shifted = _offsets("shapenet1d", [y], tasks=1000)[:, 0] + y
    assert shifted.min() >= 0 and shifted.max() < 2 * math.pi
    steps = np.remainder(shifted - y, 2 * math.pi) / 0.125
    assert np.allclose(steps, np.round(steps), atol=1e-4)
    assert set(np.round(steps).astype(int).tolist()) == set(range(17))


def test_pascal1d_offsets_are_quarter_turns_of_its_0_to_10_label_wrapped_at_10():
    shifted = _offsets("pascal1d", [9.0])[:, 0] + 9.0
    assert set(np.round(shifted, 4).tolist()) == {9.0, 1.5, 4.0, 6.5}


def test_shapenet2d_offsets_are_the_recipes_own_azimuth_and_elevation_noise():
    c0 = turntable.camera(64, turntable.DISTANCE, 0.0).world_to_camera[:3, :3]

    def label(azimuth, elevation, canonical=0.4):  # as generators/datasets/shapenet2d.py builds it
        R = turntable.camera(64, turntable.DISTANCE, elevation).world_to_camera[:3, :3] @ rotations.rot_z(
            canonical + azimuth)
        return rotations.quaternion(R @ (c0 @ rotations.rot_z(canonical)).T)

    rng = np.random.default_rng(0)
    angles = np.stack([rng.uniform(0, np.pi, (6, 4)), rng.uniform(0, np.radians(30), (6, 4))], -1)
    q = np.array([[label(a, e) for a, e in task] for task in angles])
    ep = _episode(q[:, :2], q[:, 2:])
    AUGMENTATIONS["shapenet2d"].ta(_conventions("shapenet2d"))(ep, np.random.default_rng(1), 0)
    out = np.concatenate([ep.context_y, ep.target_y], 1)
    found = set()
    for task in range(6):
        matches = [(da, de) for da in range(-10, 21) for de in range(-5, 11)
                   if all(np.allclose(out[task, i], label(a + np.radians(da), e + np.radians(de)), atol=1e-5)
                          for i, (a, e) in enumerate(angles[task]))]
        assert len(matches) == 1, matches  # one (azimuth, elevation) offset explains the whole task
        found.add(matches[0])
    assert len(found) > 1 and all(w >= 0 for w in out[..., 0].ravel())
    axes = _conventions("shapenet2d")
    pre, post = np.asarray(axes["elevation_axis"]), np.asarray(axes["azimuth_axis"])
    assert np.allclose(np.linalg.norm(pre), 1) and np.allclose(pre @ post, 0)


def test_da_moves_distractor_centres_with_their_images_and_is_a_function_of_seed_and_step():
    g = torch.Generator().manual_seed(0)
    centres = (16 + 16 * torch.rand(4, 6, 2, generator=g)).numpy()
    images = blobs(torch.from_numpy(centres.reshape(-1, 2))).numpy().reshape(4, 6, 1, 48, 48)
    hook = DataAugmentationHook(AUGMENTATIONS["distractor"].da, seed=3, positions=True)

    def run(step, x=images):
        ep = Episode(x[:, :4].copy(), centres[:, :4].copy(), x[:, 4:].copy(), centres[:, 4:].copy())
        hook(ep, np.random.default_rng(0), step)
        return ep

    a, b, c = run(5), run(5), run(6)
    assert np.array_equal(a.context_x, b.context_x) and np.array_equal(a.target_y, b.target_y)
    assert not np.array_equal(a.context_x, c.context_x)
    background = run(5, np.zeros_like(images))  # the same draws: the fill alone
    moved = np.concatenate([a.context_y, a.target_y], 1).reshape(-1, 2)
    pictures = np.concatenate([a.context_x - background.context_x, a.target_x - background.target_x], 1)
    found = np.stack([blob_centre(torch.from_numpy(p)).numpy() for p in pictures.reshape(-1, 1, 48, 48)])
    assert np.abs(moved - centres.reshape(-1, 2)).max() > 1  # labels moved ...
    assert np.allclose(found, moved, atol=0.25)  # ... to where their objects went


def test_flags_that_do_not_apply_are_usage_errors_naming_what_does():
    with pytest.raises(UsageError, match=r"--dr does not apply to dataset 'distractor' \(it has: --da, --ta"):
        check("distractor", {"dr": True})
    with pytest.raises(UsageError, match="--mr does not apply"):
        check("distractor", {"mr": True})
    with pytest.raises(UsageError, match="it has: none"):
        check("toy", {"da": True})
    everything = dict.fromkeys(STUDY_FLAGS, True)
    assert check("shapenet2d", everything).available() == list(STUDY_FLAGS)


def test_plan_orders_dr_da_ta_sets_mr_beta_and_reads_the_object_layers():
    on = dict.fromkeys(STUDY_FLAGS, True)
    plan = augmentations.plan("shapenet2d", on, steps=5000, method_defaults={"mr_beta": 0.0}, overrides={})
    hooks = augmentations.hooks("shapenet2d", plan, seed=1, conventions=_conventions("shapenet2d"))
    assert [type(h).__name__ for h in hooks] == ["DomainRandomization", "DataAugmentationHook",
                                                 "RotationTaskAugmentation"]
    assert augmentations.train_inputs("shapenet2d", ("image",), plan) == ("object_rgba",)
    assert plan.hparams == {"mr_beta": 1e-7}
    assert plan.config == {"da": True, "ta": True, "mr": True, "dr": True, "dr_every": 20}
    assert isinstance(hooks[0], DomainRandomization) and hooks[0].every == 20
    off = augmentations.plan("pascal1d", {}, 10, {}, {})
    assert augmentations.hooks("pascal1d", off, 0, {}) == ()
    assert off.hparams == {} and not any(off.config.values())
    with pytest.raises(UsageError, match="not both"):
        augmentations.plan("pascal1d", {"mr": True}, 10, {"mr_beta": 0.0}, {"mr_beta": 1e-3})
    assert isinstance(AUGMENTATIONS["pascal1d"].ta(_conventions("pascal1d")), TaskAugmentation)


def test_dr_period_keeps_the_thesis_ratio_of_redraws_per_run():
    assert dr_every(500_000) == 2000 and dr_every(5000) == 20 and dr_every(100) == 1
