import io
import math

import numpy as np
import pytest
import torch

from baselines.aggregators import AGGREGATORS, BayesianAggregation, CrossAttention, gaussian_posterior
from baselines.api import Batch, TaskSpec
from baselines.cnp import CNP
from baselines.losses import LabelHead, cos_sin_loss, nt_xent, quaternion_loss
from benchmarks.metrics import angles

TINY = {"dim": 32, "width": 4, "label_embedding": 8, "heads": 2}
SPEC = TaskSpec((1, 16, 16), 1)


def _synthetic(generator, tasks=8, k=5, t=5, size=16):
    """Label = 10 x the image's mean intensity + a per-task offset that only the context reveals."""
    level = torch.rand(tasks, k + t, 1, 1, 1, generator=generator)
    x = (level + 0.05 * torch.rand(tasks, k + t, 1, size, size, generator=generator)).clamp(0, 1)
    offset = torch.randint(0, 5, (tasks, 1, 1), generator=generator).float()
    y = 10 * level.view(tasks, k + t, 1) + offset
    return Batch(x[:, :k], y[:, :k], x[:, k:], y[:, k:])


def _random_batch(spec, tasks=3, k=4, t=2, seed=0):
    g = torch.Generator().manual_seed(seed)
    c, h, w = spec.input_shape
    x = torch.rand(tasks, k + t, c, h, w, generator=g)
    y = torch.randn(tasks, k + t, spec.label_dim, generator=g)
    if spec.label_kind == "quaternion":
        y = y / y.norm(dim=-1, keepdim=True)
    return Batch(x[:, :k], y[:, :k], x[:, k:], y[:, k:])


@pytest.mark.parametrize("aggregator", AGGREGATORS)
def test_predictions_do_not_depend_on_the_context_order(aggregator):
    method = CNP(SPEC, {**TINY, "aggregator": aggregator})
    batch = _random_batch(SPEC, k=6)
    order = torch.tensor([4, 0, 5, 2, 1, 3])
    shuffled = Batch(batch.context_x[:, order], batch.context_y[:, order], batch.target_x, batch.target_y)
    assert torch.allclose(method.predict(batch), method.predict(shuffled), atol=1e-5)


def test_gaussian_posterior_is_the_precision_weighted_update():
    mu = torch.tensor([[[1.0, -2.0], [3.0, 4.0]]])  # one task, two contexts, R = 2
    var = torch.tensor([[[1.0, 4.0], [0.5, 4.0]]])
    post_mu, post_var = gaussian_posterior(mu, var, torch.tensor([0.0, 1.0]), torch.tensor([1.0, 2.0]))
    # dim 0: precisions 1 (prior) + 1 + 2 -> var 1/4, mean 0 + 1/4 * (1 * 1 + 2 * 3) = 1.75
    # dim 1: precisions 1/2 + 1/4 + 1/4 -> var 1, mean 1 + 1 * ((-2 - 1) / 4 + (4 - 1) / 4) = 1
    assert torch.allclose(post_var, torch.tensor([[0.25, 1.0]]))
    assert torch.allclose(post_mu, torch.tensor([[1.75, 1.0]]))


def test_bayesian_aggregation_feeds_the_decoder_posterior_mean_and_variance():
    agg = BayesianAggregation(3)
    with torch.no_grad():  # mean head = identity, variance head = 1 everywhere, prior N(0, I)
        agg.mean.weight.copy_(torch.eye(3))
        agg.mean.bias.zero_()
        agg.raw_var.weight.zero_()
        agg.raw_var.bias.fill_(math.log(math.expm1(1.0 - 1e-4)))
    r = torch.randn(2, 3, 3)
    out = agg(r, torch.zeros(2, 3, 5), torch.zeros(2, 4, 5))
    assert out.shape == (2, 4, 6)
    # four unit precisions (prior + 3 contexts): variance 1/4, mean = sum(r) / 4
    assert torch.allclose(out[:, 0, :3], r.sum(1) / 4, atol=1e-5)
    assert torch.allclose(out[:, 0, 3:], torch.full((2, 3), 0.25), atol=1e-5)
    assert torch.equal(out[:, 0], out[:, 3])


def test_cross_attention_weights_an_identical_context_highest():
    torch.manual_seed(0)
    attention = CrossAttention(key_dim=16, dim=8, heads=2)
    keys = torch.randn(3, 6, 16)
    chosen = torch.tensor([4, 0, 2])
    queries = keys[torch.arange(3), chosen][:, None, :]  # each task's target is one of its contexts
    weights = attention.weights(keys, queries)  # (B, H, T, K)
    assert weights.shape == (3, 2, 1, 6)
    assert torch.allclose(weights.sum(-1), torch.ones(3, 2, 1))
    assert torch.equal(weights.argmax(-1), chosen[:, None, None].expand(3, 2, 1))
    assert attention(torch.randn(3, 6, 8), keys, queries).shape == (3, 1, 8)


def test_nt_xent_matches_a_hand_computation():
    a = torch.tensor([[1.0, 0.0], [0.0, 1.0]])  # context representations of two tasks
    b = torch.tensor([[2.0, 2.0], [1.0, -1.0]])  # target representations (norms do not matter)
    tau = 0.5
    s = 1 / math.sqrt(2) / tau  # cos = +-1/sqrt(2) between an a and a b; a0.a1 = b0.b1 = 0
    terms = [  # -log(exp(positive) / sum over the other three)
        -math.log(math.exp(s) / (1 + math.exp(s) + math.exp(s))),  # anchor a0, positive b0
        -math.log(math.exp(-s) / (1 + math.exp(s) + math.exp(-s))),  # a1, positive b1
        -math.log(math.exp(s) / (math.exp(s) + math.exp(s) + 1)),  # b0, positive a0
        -math.log(math.exp(-s) / (math.exp(s) + math.exp(-s) + 1)),  # b1, positive a1
    ]
    assert float(nt_xent(a, b, tau)) == pytest.approx(sum(terms) / 4, rel=1e-6)
    assert float(nt_xent(a, a, 0.1)) < float(nt_xent(a, a.flip(0), 0.1))  # aligned pairs cost less


def test_losses_match_the_thesis_metrics():
    g = torch.Generator().manual_seed(1)
    theta = torch.rand(50, generator=g) * 2 * math.pi
    truth = torch.rand(50, generator=g) * 2 * math.pi
    unit = torch.stack([torch.cos(theta), torch.sin(theta)], -1)
    assert np.allclose(cos_sin_loss(unit, truth).numpy(), angles.cos_sin_loss(theta.numpy(), truth.numpy()),
                       atol=1e-5)
    q = torch.randn(50, 4, generator=g, dtype=torch.float64) * 3
    q_true = torch.randn(50, 4, generator=g, dtype=torch.float64)
    q_true = q_true / q_true.norm(dim=-1, keepdim=True)
    assert np.allclose(quaternion_loss(q, q_true).numpy(), angles.quaternion_loss(q.numpy(), q_true.numpy()))
    assert float(quaternion_loss(-2 * q_true, q_true).max()) < 1e-5  # sign-invariant


@pytest.mark.parametrize("period", [2 * math.pi, 360.0])
def test_angle_head_returns_angles_in_one_period(period):
    head = LabelHead(TaskSpec((1, 8, 8), 1, "angle", period))
    out = torch.tensor([[-1.0, -1e-9], [-1.0, 0.0], [1.0, -1e-12], [0.0, -1.0], [3.0, 4.0], [1.0, 0.0]])
    pred = head.labels(out)
    assert pred.shape == (6, 1) and bool(((pred >= 0) & (pred < period)).all())
    y = torch.tensor([[0.0], [0.25 * period], [0.999 * period]])
    assert torch.allclose(head.labels(head.inputs(y)), y, atol=1e-4 * period)  # (cos, sin) in, angle out
    assert torch.allclose(head.inputs(y + period), head.inputs(y), atol=1e-5)  # periodic inputs


def test_cnp_predicts_valid_angles_and_unit_quaternions():
    angle_spec = TaskSpec((1, 16, 16), 1, "angle", 2 * math.pi)
    pred = CNP(angle_spec, TINY).predict(_random_batch(angle_spec))
    assert pred.shape == (3, 2, 1) and bool(((pred >= 0) & (pred < 2 * math.pi)).all())
    quat_spec = TaskSpec((3, 16, 16), 4, "quaternion")
    pred = CNP(quat_spec, TINY).predict(_random_batch(quat_spec))
    assert pred.shape == (3, 2, 4) and torch.allclose(pred.norm(dim=-1), torch.ones(3, 2), atol=1e-5)
    head = LabelHead(quat_spec)
    q = torch.randn(5, 4)
    assert torch.allclose(head.inputs(q), head.inputs(-q))  # q and -q are one rotation, one input


def test_vector_labels_are_scaled_for_training_and_back_in_predictions():
    head = LabelHead(TaskSpec((1, 64, 64), 2), scale=64.0)
    y = torch.tensor([[10.0, 60.0]])
    assert torch.allclose(head.inputs(y), y / 64) and float(head.loss(y / 64, y)) == 0.0
    assert torch.allclose(head.labels(y / 64), y)
    assert CNP(TaskSpec((1, 64, 64), 2), {"label_scale": "image"}).head.scale == 64.0
    with pytest.raises(ValueError, match="label_scale"):
        CNP(SPEC, {"label_scale": "pixels"})
    with pytest.raises(ValueError, match="aggregator"):
        CNP(SPEC, {"aggregator": "sum"})


@pytest.mark.parametrize("hparams", [{"aggregator": a} for a in AGGREGATORS]
                         + [{"aggregator": "max", "fcl_weight": 1.0}])
def test_a_few_training_steps_reduce_the_error(hparams):
    method = CNP(SPEC, {**TINY, "lr": 3e-3, "label_scale": 10.0, **hparams}, seed=0)
    data = torch.Generator().manual_seed(0)
    held_out = _synthetic(torch.Generator().manual_seed(99), tasks=16)

    def error():
        return float(((method.predict(held_out) - held_out.target_y) ** 2).mean())

    before = error()
    for _ in range(40):
        losses = method.train_step(_synthetic(data))
    assert error() < 0.25 * before
    assert ("fcl_loss" in losses) == ("fcl_weight" in hparams)
    assert all(math.isfinite(v) for v in losses.values())


def test_state_dict_round_trips_through_torch_load_weights_only():
    hparams = {**TINY, "aggregator": "ba", "fcl_weight": 0.5}
    method = CNP(SPEC, hparams, seed=3)
    data = torch.Generator().manual_seed(0)
    for _ in range(3):
        method.train_step(_synthetic(data))
    buffer = io.BytesIO()
    torch.save(method.state_dict(), buffer)
    buffer.seek(0)
    restored = CNP(SPEC, hparams, seed=4)  # other initial weights, all overwritten
    restored.load_state_dict(torch.load(buffer, weights_only=True))
    batch = _synthetic(data)
    assert restored.steps == 3 and torch.equal(method.predict(batch), restored.predict(batch))
    assert method.train_step(batch) == restored.train_step(batch)  # the Adam state came along too
    assert torch.equal(method.predict(batch), restored.predict(batch))


def test_initial_weights_depend_on_the_seed_only():
    torch.manual_seed(123)
    state = torch.get_rng_state()
    a, b, c = CNP(SPEC, TINY, seed=1), CNP(SPEC, TINY, seed=1), CNP(SPEC, TINY, seed=2)
    assert torch.equal(torch.get_rng_state(), state)  # construction leaves the global RNG alone
    batch = _random_batch(SPEC)
    assert torch.equal(a.predict(batch), b.predict(batch))
    assert not torch.equal(a.predict(batch), c.predict(batch))


def test_predictions_never_read_the_target_labels():
    method = CNP(SPEC, {**TINY, "aggregator": "ca", "fcl_weight": 1.0})
    batch = _random_batch(SPEC)
    changed = Batch(batch.context_x, batch.context_y, batch.target_x, batch.target_y + 100.0)
    assert torch.equal(method.predict(batch), method.predict(changed))


@pytest.mark.parametrize("aggregator", AGGREGATORS)
def test_task_representation_is_one_order_free_vector_per_task_from_the_context_alone(aggregator):
    method = CNP(SPEC, {**TINY, "aggregator": aggregator})
    batch = _random_batch(SPEC, tasks=3, k=5)
    z = method.task_representation(batch)
    assert z.shape == (3, 32) and torch.isfinite(z).all()
    order = torch.tensor([3, 1, 4, 0, 2])
    other_targets = Batch(batch.context_x[:, order], batch.context_y[:, order], batch.target_x[:, :1] * 0,
                          batch.target_y[:, :1])
    assert torch.allclose(method.task_representation(other_targets), z, atol=1e-5)
    assert not torch.allclose(z[0], z[1])


def test_describe_names_the_aggregator_and_fcl():
    assert CNP.describe({**CNP.defaults, "aggregator": "ca"})[0] == ["CA"]
    assert CNP.describe({**CNP.defaults, "fcl_weight": 1.0})[0] == ["max", "FCL"]
    words, covered = CNP.describe({**CNP.defaults, "fcl_weight": 0.5})
    assert words == ["max", "FCL 0.5"] and covered == {"aggregator", "fcl_weight"}


@pytest.mark.parametrize("aggregator", AGGREGATORS)
def test_predictions_for_several_context_sizes_equal_predicting_each_size(aggregator):
    method = CNP(SPEC, {**TINY, "aggregator": aggregator})
    batch = _random_batch(SPEC, tasks=2, k=6, t=3)
    fast = method.predict_context_sizes(batch, [1, 3, 6])
    for k, pred in zip([1, 3, 6], fast, strict=True):
        alone = Batch(batch.context_x[:, :k], batch.context_y[:, :k], batch.target_x, batch.target_y)
        assert torch.allclose(pred, method.predict(alone), atol=1e-5)
    assert not torch.allclose(fast[0], fast[2])
