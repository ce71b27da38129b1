"""The grasping methods on synthetic batches: shapes and ranges, how each uses the context, and that
each learns what it can learn."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from baselines.api import GraspBatch, TaskSpec
from baselines.grasp.condex import ConDex
from baselines.grasp.dexnet import DexNet
from baselines.grasp.igml import IGML
from baselines.grasp.random_grasp import RandomGrasp

SPEC = TaskSpec((1, 32, 32), 1, "binary")
SMALL = {"width": 4, "hidden": 16}
METHODS = [(DexNet, SMALL), (ConDex, {**SMALL, "dim": 16}), (IGML, SMALL), (IGML, {**SMALL, "adapt": "head"}),
           (RandomGrasp, {})]


def batch(b: int, k: int, t: int, seed: int = 0, outcome=None) -> GraspBatch:
    """Crops of a table at 0.6 m with a box 2-5 cm high; z between box top and table. ``outcome``:
    a function of (task bits (B,), z (B, N, 1)) -> labels; default random."""
    g = torch.Generator().manual_seed(seed)
    n = k + t
    depth = torch.full((b, n, 1, 32, 32), 0.6)
    top = 0.6 - 0.02 - 0.03 * torch.rand(b, n, 1, 1, 1, generator=g)
    depth[..., 8:24, 8:24] = top.expand(-1, -1, -1, 16, 16)
    z = top[..., 0, 0] + (0.6 - top[..., 0, 0]) * torch.rand(b, n, 1, generator=g)
    bits = torch.rand(b, generator=g) > 0.5
    y = (torch.rand(b, n, 1, generator=g) > 0.5).float() if outcome is None else outcome(bits, z).float()
    return GraspBatch(depth[:, :k], z[:, :k], y[:, :k], depth[:, k:], z[:, k:], y[:, k:])


@pytest.mark.parametrize("cls,hparams", METHODS)
@pytest.mark.parametrize("k", [0, 1, 6])
def test_predictions_are_qualities_of_each_target(cls, hparams, k, one_thread):
    method = cls(SPEC, hparams, seed=0)
    b = batch(3, k, 5)
    method.train_step(b)
    q = method.predict(b)
    assert q.shape == (3, 5, 1) and q.dtype == torch.float32
    assert bool(((q >= 0) & (q <= 1)).all())
    sizes = method.predict_context_sizes(b, [0, k])
    assert [s.shape for s in sizes] == [(3, 5, 1), (3, 5, 1)]


@pytest.mark.parametrize("cls,hparams", METHODS[:4])
def test_every_network_fits_a_grasp_rule_of_the_depth(cls, hparams, one_thread):
    """Success when the fingertips are in the lower half of the box: a function of (crop, z) alone."""
    torch.manual_seed(0)
    method = cls(SPEC, {**hparams, "lr": 3e-3}, seed=0)

    def rule(bits, z):  # noqa: ARG001
        return z > 0.6 - 0.012

    first = None
    for step in range(100):
        losses = method.train_step(batch(6, 4, 12, seed=step, outcome=rule))
        first = first if first is not None else losses["loss"]
    test = batch(16, 4, 12, seed=999, outcome=rule)
    error = float(((method.predict(test) > 0.5).float() != test.target_y).float().mean())
    assert losses["loss"] < 0.7 * first and error < 0.2, (first, losses, error)


def test_condex_learns_an_objects_hidden_physics_from_its_context(one_thread):
    """Every grasp of an object succeeds or every one fails, by a bit the crops do not show: nothing
    that ignores the context beats a coin, ConDex with a context does."""
    torch.manual_seed(0)
    method = ConDex(SPEC, {**SMALL, "dim": 16, "lr": 3e-3}, seed=0)

    def hidden(bits, z):
        return bits[:, None, None].expand_as(z)

    for step in range(150):
        method.train_step(batch(8, 1 + step % 5, 8, seed=step, outcome=hidden))
    test = batch(64, 5, 8, seed=999, outcome=hidden)
    q0, q5 = method.predict_context_sizes(test, [0, 5])
    assert float(((q5 > 0.5).float() != test.target_y).float().mean()) < 0.1
    assert float(((q0 > 0.5).float() != test.target_y).float().mean()) > 0.3


def test_condex_context_sizes_agree_with_predict_and_the_mean_ignores_order(one_thread):
    method = ConDex(SPEC, {**SMALL, "dim": 16}, seed=0)
    b = batch(2, 6, 4)
    for k, q in zip([0, 3, 6], method.predict_context_sizes(b, [0, 3, 6]), strict=True):
        torch.testing.assert_close(q, method.predict(b.with_context(k)))
    order = torch.tensor([5, 2, 0, 1, 4, 3])
    shuffled = GraspBatch(b.context_depth[:, order], b.context_z[:, order], b.context_y[:, order],
                          b.target_depth, b.target_z, b.target_y)
    torch.testing.assert_close(method.predict(shuffled), method.predict(b))
    flipped = dataclasses.replace(b, context_y=1 - b.context_y)
    assert not torch.allclose(method.predict(flipped), method.predict(b))


def test_dexnet_ignores_the_context_and_igml_adapts_to_it(one_thread):
    b = batch(2, 6, 4)
    dexnet, igml = DexNet(SPEC, SMALL, seed=0), IGML(SPEC, {**SMALL, "inner_lr": 1.0}, seed=0)
    torch.testing.assert_close(dexnet.predict(b), dexnet.predict(b.with_context(0)))
    flipped = dataclasses.replace(b, context_y=1 - b.context_y)
    assert not torch.allclose(igml.predict(flipped), igml.predict(b))
    # an empty context adapts nothing: the meta-parameters' own prediction
    plain = torch.sigmoid(igml.net(b.target_depth.flatten(0, 1), b.target_z.flatten(0, 1)))
    torch.testing.assert_close(igml.predict(b.with_context(0)), plain.detach().unflatten(0, (2, 4)))


def test_random_scores_are_uniform_and_seeded():
    b = batch(4, 0, 500)
    q = RandomGrasp(SPEC, seed=3).predict(b)
    assert 0.45 < float(q.mean()) < 0.55
    torch.testing.assert_close(q, RandomGrasp(SPEC, seed=3).predict(b))
    assert not torch.allclose(q, RandomGrasp(SPEC, seed=4).predict(b))


@pytest.mark.parametrize("cls,hparams", METHODS)
def test_state_dicts_round_trip(cls, hparams, one_thread):
    a = cls(SPEC, hparams, seed=0)
    b = batch(2, 3, 4)
    a.train_step(b)
    other = cls(SPEC, hparams, seed=1)
    other.load_state_dict(a.state_dict())
    if cls is not RandomGrasp:
        torch.testing.assert_close(other.predict(b), a.predict(b))


@pytest.mark.parametrize("cls", [DexNet, ConDex, IGML, RandomGrasp])
def test_a_non_binary_task_is_refused(cls):
    with pytest.raises(ValueError, match="binary"):
        cls(TaskSpec((1, 32, 32), 2, "vector"))


@pytest.mark.parametrize("cls,hparams", METHODS[:3])
def test_bf16_runs_and_predicts_float32(cls, hparams, one_thread):
    method = cls(SPEC, hparams, seed=0, precision="bf16")
    b = batch(2, 3, 4)
    assert torch.isfinite(torch.tensor(method.train_step(b)["loss"]))
    assert method.predict(b).dtype == torch.float32
