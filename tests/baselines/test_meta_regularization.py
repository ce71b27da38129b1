"""MR: the Gaussian weights' KL by hand, reparameterised samples, and the CNP's loss with and without it."""

import io
import math

import pytest
import torch
from torch import nn

from baselines.api import Batch, TaskSpec
from baselines.cnp import CNP
from baselines.meta_regularization import GaussianWeights

TINY = {"dim": 16, "width": 4, "label_embedding": 4, "heads": 2}
SPEC = TaskSpec((1, 16, 16), 1)


def _batch(seed=0, tasks=3, k=4, t=3):
    g = torch.Generator().manual_seed(seed)
    x = torch.rand(tasks, k + t, 1, 16, 16, generator=g)
    y = torch.randn(tasks, k + t, 1, generator=g)
    return Batch(x[:, :k], y[:, :k], x[:, k:], y[:, k:])


def test_kl_is_the_closed_form_of_every_weight_against_a_standard_normal():
    module = nn.Linear(3, 2)
    weights = GaussianWeights(module, sigma0=0.1)
    n = sum(p.numel() for p in module.parameters())
    mu2 = sum(float((p.detach() ** 2).sum()) for p in module.parameters())
    expected = 0.5 * (n * 0.1**2 + mu2 - n) - n * math.log(0.1)
    assert float(weights.kl().detach()) == pytest.approx(expected, rel=1e-5)
    assert float(weights.kl().detach()) > 0
    assert sorted(k for k, _ in weights.named_parameters()) == ["rho.bias", "rho.weight"]  # not the module


def test_samples_are_reparameterised_around_the_means():
    module = nn.Linear(200, 50)
    weights = GaussianWeights(module, sigma0=0.05)
    torch.manual_seed(0)
    sample = weights.sample()
    noise = (sample["weight"] - module.weight).detach()
    assert float(noise.std()) == pytest.approx(0.05, rel=0.05)
    sample["weight"].sum().backward()  # gradients reach both the means and the standard deviations
    assert module.weight.grad is not None and weights.rho["weight"].grad.abs().sum() > 0


def test_cnp_mr_adds_beta_times_a_positive_kl_and_nothing_when_off():
    torch.manual_seed(0)
    off = CNP(SPEC, TINY).train_step(_batch())
    assert "kl" not in off and off["loss"] == pytest.approx(off["task_loss"])
    method = CNP(SPEC, {**TINY, "mr_beta": 1e-3})
    out = method.train_step(_batch())
    assert out["kl"] > 0 and out["loss"] == pytest.approx(out["task_loss"] + 1e-3 * out["kl"], rel=1e-5)
    assert all(p.grad is not None and float(p.grad.abs().sum()) > 0 for p in method.mr.parameters())
    assert float(method.mr.kl().detach()) == pytest.approx(out["kl"], rel=1e-2)  # on the image encoder
    batch = _batch(1)
    assert torch.equal(method.predict(batch), method.predict(batch))  # predictions use the means


def test_cnp_mr_state_round_trips_and_training_continues_identically():
    a = CNP(SPEC, {**TINY, "mr_beta": 1e-4})
    a.train_step(_batch())
    buffer = io.BytesIO()
    torch.save(a.state_dict(), buffer)
    buffer.seek(0)
    b = CNP(SPEC, {**TINY, "mr_beta": 1e-4}, seed=3)
    b.load_state_dict(torch.load(buffer, weights_only=True))
    torch.manual_seed(5)
    la = a.train_step(_batch(2))
    torch.manual_seed(5)
    assert la == b.train_step(_batch(2))
    with pytest.raises(ValueError, match="mr_beta"):
        CNP(SPEC, {**TINY, "mr_beta": -1.0})
