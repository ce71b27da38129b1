"""GAML, Vanilla-ML and FFB6D-lite as methods: context permutation invariance, any K, learning on
toy boxes, prediction shapes, checkpoints, hyperparameter checks."""

import io
from dataclasses import replace

import pytest
import torch

from baselines.api import PoseBatch
from baselines.gaml.method import GAML, FFB6DLite
from tests.baselines.gaml.boxes import box_batch

TINY = {"hidden": 32, "feature_dim": 16, "width": 4, "point_width": 16}
METHODS = [(GAML, {}), (GAML, {"decoder": "vanilla-ml"}), (GAML, {"neighbours": 3}), (FFB6DLite, {})]
IDS = ["gaml", "vanilla-ml", "gaml-k3", "ffb6d-lite"]


def _latent(method, batch):
    features = method.net.features(batch.context_rgb, batch.context_points, batch.context_pixels)
    return method.net.latent(features, batch.context_offsets, batch.context_seg)


def test_the_context_latent_ignores_the_order_of_images_and_points():
    method = GAML(hparams=TINY)
    batch = box_batch(torch.Generator().manual_seed(0), k=5)
    images = torch.tensor([3, 0, 4, 1, 2])
    points = torch.randperm(64, generator=torch.Generator().manual_seed(1))
    shuffled = replace(
        batch, context_rgb=batch.context_rgb[:, images],
        context_points=batch.context_points[:, images][:, :, points],
        context_pixels=batch.context_pixels[:, images][:, :, points],
        context_seg=batch.context_seg[:, images][:, :, points],
        context_offsets=batch.context_offsets[:, images][:, :, points])
    with torch.no_grad():
        z, z_shuffled = _latent(method, batch), _latent(method, shuffled)
        assert z.shape == (2, 9, 32)
        assert torch.allclose(z, z_shuffled, atol=1e-5)
        # and it does depend on the context's labels
        other = replace(batch, context_offsets=batch.context_offsets.flip(-2))
        assert not torch.allclose(z, _latent(method, other), atol=1e-3)
        # so the targets' segmentation and offsets are the same too
        targets = method.net.features(batch.target_rgb, batch.target_points, batch.target_pixels)
        every = torch.ones(batch.target_seg.shape, dtype=torch.bool)
        for a, b in ((method.net.segment(targets, z), method.net.segment(targets, z_shuffled)),
                     (method.net.offsets(targets, every, z, batch.keypoints),
                      method.net.offsets(targets, every, z_shuffled, batch.keypoints))):
            assert torch.allclose(a, b, atol=1e-5)


@pytest.mark.parametrize(("cls", "hparams"), METHODS, ids=IDS)
def test_predict_returns_a_rotation_and_translation_per_target_for_any_context_size(cls, hparams):
    method = cls(hparams={**TINY, **hparams})
    for k in (1, 4):
        batch = box_batch(torch.Generator().manual_seed(k), tasks=2, k=k, t=3)
        pose = method.predict(batch)
        assert pose.shape == (2, 3, 12)
        rotation = pose[..., :9].unflatten(-1, (3, 3))
        identity = torch.eye(3).expand_as(rotation)
        assert torch.allclose(rotation @ rotation.transpose(-1, -2), identity, atol=1e-5)
        assert torch.allclose(torch.linalg.det(rotation), torch.ones(2, 3), atol=1e-5)
        assert torch.isfinite(pose).all()


@pytest.mark.parametrize(("cls", "hparams"), METHODS[:2] + METHODS[3:], ids=IDS[:2] + IDS[3:])
def test_a_few_dozen_steps_on_toy_boxes_reduce_both_losses(cls, hparams):
    method = cls(hparams={**TINY, **hparams, "lr": 1e-2})
    g = torch.Generator().manual_seed(2)
    batches = [box_batch(g, tasks=2, k=2, t=3, m=48, size=24, rotate=False) for _ in range(3)]
    first = [method.train_step(b) for b in batches]
    for step in range(60):
        method.train_step(batches[step % 3])
    last = [method.train_step(b) for b in batches]
    for key in ("seg_loss", "kp_loss"):
        before, after = sum(s[key] for s in first), sum(s[key] for s in last)
        assert after < 0.85 * before, (key, before, after)


def test_the_context_free_baseline_has_no_context_path():
    method = FFB6DLite(hparams=TINY)
    assert method.net.encoder is None
    batch = box_batch(torch.Generator().manual_seed(3))
    blank = replace(batch, context_rgb=torch.zeros_like(batch.context_rgb),
                    context_offsets=torch.zeros_like(batch.context_offsets))
    assert torch.equal(method.predict(batch), method.predict(blank))


@pytest.mark.parametrize(("cls", "hparams"), [METHODS[0], METHODS[3]], ids=[IDS[0], IDS[3]])
def test_a_checkpoint_round_trip_gives_identical_predictions_and_training(cls, hparams):
    g = torch.Generator().manual_seed(4)
    batches = [box_batch(g) for _ in range(3)]
    method = cls(hparams={**TINY, **hparams}, seed=0)
    method.train_step(batches[0])
    buffer = io.BytesIO()
    torch.save(method.state_dict(), buffer)
    buffer.seek(0)
    restored = cls(hparams={**TINY, **hparams}, seed=1)
    assert not torch.equal(restored.predict(batches[1]), method.predict(batches[1]))
    restored.load_state_dict(torch.load(buffer, weights_only=True))
    assert torch.equal(restored.predict(batches[1]), method.predict(batches[1]))
    assert restored.train_step(batches[2]) == method.train_step(batches[2])
    assert restored.steps == method.steps == 2


def test_the_initial_weights_are_a_function_of_the_seed():
    batch = box_batch(torch.Generator().manual_seed(5))
    state = torch.random.get_rng_state()
    a, b = GAML(hparams=TINY, seed=7), GAML(hparams=TINY, seed=7)
    assert torch.equal(torch.random.get_rng_state(), state)
    assert torch.equal(a.predict(batch), b.predict(batch))


def test_bad_hyperparameters_and_batches_are_refused():
    with pytest.raises(ValueError, match="decoder"):
        GAML(hparams={"decoder": "mlp"})
    with pytest.raises(ValueError, match="neighbours"):
        GAML(hparams={"neighbours": 9})
    with pytest.raises(ValueError, match="decoder"):
        FFB6DLite(hparams={"decoder": "gaml"})  # not one of its hyperparameters
    with pytest.raises(ValueError, match="vote_kernel"):
        GAML(hparams={"vote_kernel": "epanechnikov"})
    batch = box_batch(torch.Generator().manual_seed(6))
    with pytest.raises(ValueError, match="target_offsets"):
        PoseBatch(**{**vars(batch), "target_offsets": batch.target_offsets[..., :8, :]})


@pytest.mark.parametrize(("cls", "hparams"), [METHODS[i] for i in (0, 1, 3)], ids=[IDS[i] for i in (0, 1, 3)])
def test_training_updates_every_parameter_end_to_end(cls, hparams):
    method = cls(hparams={**TINY, **hparams})
    before = {name: p.detach().clone() for name, p in method.net.named_parameters()}
    batch = box_batch(torch.Generator().manual_seed(7))
    for _ in range(2):  # the output layers start at zero: the rest learns from the second step on
        method.train_step(batch)
    frozen = [name for name, p in method.net.named_parameters() if torch.equal(p, before[name])]
    assert not frozen
    assert (method.net.encoder is None) == (cls is FFB6DLite)


@pytest.mark.parametrize(("cls", "hparams"), METHODS[:2] + METHODS[3:], ids=IDS[:2] + IDS[3:])
def test_the_offset_error_is_the_l1_of_the_offsets_at_the_true_object_points(cls, hparams):
    method = cls(hparams={**TINY, **hparams})
    batch = box_batch(torch.Generator().manual_seed(3), tasks=2, k=2, t=3)
    seg = batch.target_seg.clone()
    seg[1, 2] = 0  # an image with no point on the object has no offset error
    batch = replace(batch, target_seg=seg)
    poses, error = method.predict_with_offset_error(batch)
    assert torch.equal(poses, method.predict(batch))
    assert error.shape == (2, 3) and torch.isnan(error[1, 2]) and torch.isfinite(error.flatten()[:5]).all()
    with torch.no_grad():
        features, z = method._prediction_set(batch)
        every = torch.ones(seg.shape, dtype=torch.bool)
        offsets = method.net.offsets(features, every, z, batch.keypoints).view(*seg.shape, 9, 3)
    on = seg[0, 1] > 0.5
    expected = (offsets[0, 1][on] - batch.target_offsets[0, 1][on]).abs().sum(-1).mean()
    assert torch.allclose(error[0, 1], expected, atol=1e-6)
    # and it is 0 when the predicted offsets are the true ones
    exact = replace(batch, target_offsets=offsets)
    error = method.predict_with_offset_error(exact)[1]
    assert torch.allclose(error.nan_to_num(0.0), torch.zeros(2, 3), atol=1e-6)


def test_the_learning_rate_halves_every_half_life_steps_and_is_constant_by_default():
    g = torch.Generator().manual_seed(8)
    batch = box_batch(g, tasks=1, k=1, t=1)
    constant, decaying = GAML(hparams=TINY), GAML(hparams={**TINY, "half_life": 2})
    for _ in range(4):
        constant.train_step(batch)
        decaying.train_step(batch)
    assert constant.opt.param_groups[0]["lr"] == constant.hparams["lr"] == 1e-3
    # the 4th step (3 taken before it) ran at lr / 2^(3/2), the next runs at lr / 4
    assert decaying.opt.param_groups[0]["lr"] == pytest.approx(1e-3 * 0.5 ** 1.5)
    assert decaying.learning_rate() == pytest.approx(2.5e-4)
    with pytest.raises(ValueError, match="half_life"):
        GAML(hparams={"half_life": -1})
