"""MAML through torch.func: vmap against a loop, second order against explicit autograd, adaptation,
outputs per label kind, learning on a synthetic task family, checkpoints."""

import io
import math

import pytest
import torch
from torch.func import functional_call

from baselines.api import Batch, TaskSpec
from baselines.maml import MAML, adapt, task_losses

TINY = {"width": 4, "feature_dim": 8, "hidden": 8}
SPECS = {
    "vector": TaskSpec((1, 16, 16), 2, "vector"),
    "angle": TaskSpec((1, 16, 16), 1, "angle", 2 * math.pi),
    "quaternion": TaskSpec((1, 16, 16), 4, "quaternion"),
    "binary": TaskSpec((1, 16, 16), 1, "binary"),
}


def _labels(kind: str, shape: tuple[int, ...], g: torch.Generator) -> torch.Tensor:
    if kind == "angle":
        return torch.rand(*shape, 1, generator=g) * 2 * math.pi
    if kind == "quaternion":
        q = torch.randn(*shape, 4, generator=g)
        return q / q.norm(dim=-1, keepdim=True)
    if kind == "binary":
        return (torch.rand(*shape, 1, generator=g) > 0.5).float()
    return torch.randn(*shape, 2, generator=g)


def _batch(kind: str = "vector", b: int = 3, k: int = 5, t: int = 4, seed: int = 0,
           dtype: torch.dtype = torch.float32) -> Batch:
    g = torch.Generator().manual_seed(seed)
    return Batch(torch.rand(b, k, 1, 16, 16, generator=g, dtype=dtype), _labels(kind, (b, k), g).to(dtype),
                 torch.rand(b, t, 1, 16, 16, generator=g, dtype=dtype), _labels(kind, (b, t), g).to(dtype))


def _maml(kind: str = "vector", seed: int = 0, **hparams) -> MAML:
    torch.manual_seed(seed)
    return MAML(SPECS[kind], {**TINY, **hparams})


def _meta_grads(m: MAML, batch: Batch) -> tuple[torch.Tensor, list[torch.Tensor]]:
    m.opt.zero_grad()
    loss, _ = m.meta_loss(batch)
    loss.backward()
    return loss.detach(), [p.grad.clone() for p in m.net.parameters()]


@pytest.mark.parametrize("first_order", [False, True])
@pytest.mark.parametrize("adapt_", ["all", "head"])
def test_vmap_over_tasks_equals_a_per_task_loop(first_order, adapt_):
    m = _maml(first_order=first_order, adapt=adapt_, inner_steps=2, inner_lr=0.1)
    m.net.double()
    batch = _batch(dtype=torch.float64)
    loss_v, grads_v = _meta_grads(m, batch)
    m.vectorize = False
    loss_l, grads_l = _meta_grads(m, batch)
    assert torch.allclose(loss_v, loss_l, rtol=1e-10, atol=1e-12)
    for a, b in zip(grads_v, grads_l, strict=True):
        assert torch.allclose(a, b, rtol=1e-8, atol=1e-12)


def _unrolled_meta_grads(m: MAML, batch: Batch, steps: int, lr: float,
                         first_order: bool) -> list[torch.Tensor]:
    """The textbook autograd path: per task, SGD steps with torch.autograd.grad (create_graph for
    second order), the target loss of the adapted weights, the mean over tasks, backward."""
    names = [n for n, _ in m.net.named_parameters()]
    meta = list(m.net.parameters())
    total = 0.0
    for cx, cy, tx, ty in zip(batch.context_x, batch.context_y, batch.target_x, batch.target_y, strict=True):
        weights = list(meta)
        for _ in range(steps):
            inner = m.labels.loss(functional_call(m.net, dict(zip(names, weights, strict=True)), (cx,)), cy)
            grads = torch.autograd.grad(inner, weights, create_graph=not first_order)
            weights = [w - lr * g for w, g in zip(weights, grads, strict=True)]
        adapted = dict(zip(names, weights, strict=True))
        total = total + m.labels.loss(functional_call(m.net, adapted, (tx,)), ty)
    return torch.autograd.grad(total / batch.context_x.shape[0], meta)


def test_second_order_meta_gradient_matches_unrolled_autograd_and_differs_from_first_order():
    steps, lr = 3, 0.5
    batch = _batch(dtype=torch.float64)
    second = _maml(inner_steps=steps, inner_lr=lr)
    first = _maml(inner_steps=steps, inner_lr=lr, first_order=True)
    for m in (second, first):
        m.net.double()
    _, g2 = _meta_grads(second, batch)
    _, g1 = _meta_grads(first, batch)
    ref2 = _unrolled_meta_grads(second, batch, steps, lr, first_order=False)
    ref1 = _unrolled_meta_grads(first, batch, steps, lr, first_order=True)
    for a, b in zip(g2, ref2, strict=True):
        assert torch.allclose(a, b, rtol=1e-7, atol=1e-10)
    for a, b in zip(g1, ref1, strict=True):
        assert torch.allclose(a, b, rtol=1e-7, atol=1e-10)
    flat1, flat2 = torch.cat([g.flatten() for g in g1]), torch.cat([g.flatten() for g in g2])
    assert (flat1 - flat2).norm() > 1e-3 * flat2.norm()


@pytest.mark.parametrize("kind", sorted(SPECS))
def test_inner_adaptation_reduces_the_context_loss(kind):
    m = _maml(kind)
    batch = _batch(kind)
    forward, params, cx, _ = m._setup(batch.context_x, batch.target_x, sample=False)
    params = {k: p.detach() for k, p in params.items()}
    for x, y in zip(cx, batch.context_y, strict=True):
        before = m.labels.loss(forward(params, x), y)
        after = m.labels.loss(forward(adapt(forward, params, x, y, m.labels.loss, 10, 0.1), x), y)
        assert after < before


@pytest.mark.parametrize("kind", sorted(SPECS))
def test_predictions_are_valid_labels_of_the_kind_under_no_grad(kind):
    m = _maml(kind, inner_steps=2)
    batch = _batch(kind, t=6)
    with torch.no_grad():  # as the runner calls it
        pred = m.predict(batch)
    assert pred.shape == batch.target_y.shape and torch.isfinite(pred).all()
    assert torch.equal(pred, m.predict(batch))  # deterministic, nothing trained
    if kind == "angle":
        assert ((pred >= 0) & (pred < 2 * math.pi)).all()
    if kind == "quaternion":
        assert torch.allclose(pred.norm(dim=-1), torch.ones(pred.shape[:-1]), atol=1e-5)
    if kind == "binary":
        assert ((pred >= 0) & (pred <= 1)).all()


def test_angles_decode_into_the_label_period():
    spec = TaskSpec((1, 16, 16), 1, "angle", 360.0)
    torch.manual_seed(0)
    pred = MAML(spec, TINY).predict(_batch("angle"))
    assert ((pred >= 0) & (pred < 360.0)).all()


def test_pixel_labels_are_scaled_for_training_and_back_for_prediction():
    m = _maml(pixel_labels=True, inner_steps=0)
    raw = m.adapted_outputs(_batch())
    assert torch.allclose(m.predict(_batch()), raw * 16)
    y = torch.full((1, 1, 2), 8.0)
    assert torch.isclose(m.labels.loss(torch.full((1, 1, 2), 0.5), y), torch.tensor(0.0))


def _family(batch_seed: int, b: int = 8, k: int = 5, t: int = 5) -> Batch:
    """Tasks y = a * (mean intensity of the image), one slope a in [0.5, 2] per task."""
    g = torch.Generator().manual_seed(batch_seed)
    a = 0.5 + 1.5 * torch.rand(b, 1, 1, generator=g)

    def images(n):
        level = torch.rand(b, n, 1, 1, 1, generator=g)
        return (level + 0.1 * torch.rand(b, n, 1, 16, 16, generator=g)).clamp(0, 1)

    cx, tx = images(k), images(t)
    return Batch(cx, a * cx.mean((2, 3, 4))[..., None], tx, a * tx.mean((2, 3, 4))[..., None])


@pytest.mark.parametrize("hparams", [{"lr": 3e-3}, {"adapt": "head", "first_order": True, "lr": 1e-2},
                                     {"adapt": "head", "mr_beta": 1e-6, "lr": 3e-3}])
def test_a_few_train_steps_reduce_the_outer_loss_on_a_task_family(hparams):
    spec = TaskSpec((1, 16, 16), 1, "vector")
    torch.manual_seed(0)
    inner = {"inner_steps": 2, "inner_lr": 0.1}
    m = MAML(spec, {"width": 8, "feature_dim": 16, "hidden": 16, **inner, **hparams})
    held_out = _family(10_000, b=16)

    def outer_loss() -> float:
        forward, params, cx, tx = m._setup(held_out.context_x, held_out.target_x, sample=False)
        return float(task_losses(forward, params, cx, held_out.context_y, tx, held_out.target_y,
                                 m.labels.loss, 2, 0.1).mean().detach())

    before = outer_loss()
    for step in range(30):
        m.train_step(_family(step))
    assert outer_loss() < 0.6 * before


@pytest.mark.parametrize("hparams", [{}, {"adapt": "head", "mr_beta": 1e-4}])
def test_state_dict_round_trips_through_weights_only_load(hparams):
    a = _maml(**hparams)
    batch = _batch()
    a.train_step(batch)
    buffer = io.BytesIO()
    torch.save(a.state_dict(), buffer)
    buffer.seek(0)
    b = _maml(seed=1, **hparams)
    b.load_state_dict(torch.load(buffer, weights_only=True))
    with torch.no_grad():
        assert torch.equal(a.predict(batch), b.predict(batch))
    # training goes on identically too (Adam moments restored; MR samples from the torch RNG)
    torch.manual_seed(5)
    la = a.train_step(_batch(seed=1))
    torch.manual_seed(5)
    lb = b.train_step(_batch(seed=1))
    assert la == lb and b.steps == 2


def test_mr_adds_the_gaussian_kl_and_predicts_with_the_posterior_mean():
    m = _maml(adapt="head", mr_beta=1e-3)
    sigma = 1e-2
    n = sum(p.numel() for p in m.net.encoder.parameters())
    mu2 = sum(float((p.detach() ** 2).sum()) for p in m.net.encoder.parameters())
    expected = 0.5 * (n * sigma**2 + mu2 - n) - n * math.log(sigma)
    assert math.isclose(float(m.kl().detach()), expected, rel_tol=1e-4)
    out = m.train_step(_batch())
    assert math.isclose(out["loss"], out["target_loss"] + 1e-3 * out["kl"], rel_tol=1e-5)
    assert all(p.grad is not None and p.grad.abs().sum() > 0 for p in m.rho.parameters())
    batch = _batch()
    assert torch.equal(m.predict(batch), m.predict(batch))


def test_invalid_hyperparameters_are_refused():
    with pytest.raises(ValueError, match="adapt='head'"):
        _maml(mr_beta=1e-4)
    with pytest.raises(ValueError, match="adapt"):
        _maml(adapt="encoder")
    with pytest.raises(ValueError, match="no hyperparameter"):
        _maml(beta=1.0)


@pytest.mark.parametrize("adapt", ["head", "all"])
def test_predictions_for_several_context_sizes_equal_predicting_each_size(adapt):
    m = _maml(adapt=adapt)
    batch = _batch(k=5)
    fast = m.predict_context_sizes(batch, [1, 5])
    for k, pred in zip([1, 5], fast, strict=True):
        alone = Batch(batch.context_x[:, :k], batch.context_y[:, :k], batch.target_x, batch.target_y)
        assert torch.allclose(pred, m.predict(alone), atol=1e-5)
    assert not torch.allclose(fast[0], fast[1])
