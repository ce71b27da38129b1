"""Every baseline family under each precision: it trains and predicts on tiny inputs, fp32 is
repeatable to the bit, bf16 really computes in bfloat16 (and stays close to fp32), predictions
leave in float32, and an unknown precision is refused. Speed is `mvbench perf --case training`'s."""

import collections
import io
import math

import pytest
import torch
from torch.utils._python_dispatch import TorchDispatchMode

from baselines.api import PRECISIONS, Batch, TaskSpec, float32
from baselines.cnp import CNP
from baselines.context_mean import ContextMean
from baselines.gaml.method import GAML, FFB6DLite
from baselines.maml import MAML
from tests.baselines.gaml.boxes import box_batch

SPEC = TaskSpec((1, 16, 16), 1, "angle", 2 * math.pi)
CNP_TINY = {"dim": 16, "width": 4, "label_embedding": 4, "heads": 2}
MAML_TINY = {"inner_steps": 2, "width": 4, "feature_dim": 8, "hidden": 8}
POSE_TINY = {"hidden": 16, "feature_dim": 8, "width": 4, "point_width": 8, "kp_points": 8}
IMAGE_METHODS = {
    "cnp-mean": (CNP, {**CNP_TINY, "aggregator": "mean"}),
    "cnp-max-fcl": (CNP, {**CNP_TINY, "fcl_weight": 1.0}),
    "cnp-ba": (CNP, {**CNP_TINY, "aggregator": "ba"}),
    "cnp-ca-mr": (CNP, {**CNP_TINY, "aggregator": "ca", "mr_beta": 1e-3}),
    "maml-all": (MAML, MAML_TINY),
    "maml-all-first-order": (MAML, {**MAML_TINY, "first_order": True}),
    "maml-head": (MAML, {**MAML_TINY, "adapt": "head"}),
    "maml-head-mr": (MAML, {**MAML_TINY, "adapt": "head", "mr_beta": 1e-3}),
}
POSE_METHODS = {
    "gaml": (GAML, POSE_TINY),
    "vanilla-ml": (GAML, {**POSE_TINY, "decoder": "vanilla-ml"}),
    "ffb6d-lite": (FFB6DLite, POSE_TINY),
}
METHODS = {**IMAGE_METHODS, **POSE_METHODS, "context-mean": (ContextMean, {})}


pytestmark = pytest.mark.usefixtures("one_thread")  # tiny tensors: a second thread only adds contention


def _image_batch(seed: int) -> Batch:
    g = torch.Generator().manual_seed(seed)
    x = torch.rand(2, 6, 1, 16, 16, generator=g)
    y = torch.rand(2, 6, 1, generator=g) * 2 * math.pi
    return Batch(x[:, :3], y[:, :3], x[:, 3:], y[:, 3:])


def _batches(name: str) -> list:
    if name in POSE_METHODS:
        g = torch.Generator().manual_seed(0)
        return [box_batch(g, tasks=2, k=2, t=2, m=32, size=16) for _ in range(2)]
    return [_image_batch(seed) for seed in range(2)]


def _build(name: str, precision: str):
    cls, hparams = METHODS[name]
    torch.manual_seed(0)  # MR's weight samples come from the global RNG
    if name in POSE_METHODS:
        return cls(hparams=hparams, seed=0, precision=precision)
    return cls(SPEC, hparams, seed=0, precision=precision)


def _train_and_predict(name: str, precision: str):
    method, batches = _build(name, precision), _batches(name)
    losses = [method.train_step(b) for b in batches]
    return method, losses, method.predict(batches[0])


def _parameters(method) -> dict[str, torch.Tensor]:
    net = getattr(method, "net", None)
    return {} if net is None else {k: v.detach().clone() for k, v in net.state_dict().items()}


class _MatrixDtypes(TorchDispatchMode):
    """The dtypes convolutions and matrix products run in."""

    OPS = ("aten.convolution", "aten.mm", "aten.addmm", "aten.bmm")

    def __init__(self) -> None:
        super().__init__()
        self.seen: collections.Counter = collections.Counter()

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        if str(func.overloadpacket) in self.OPS:
            self.seen[next(a.dtype for a in args if isinstance(a, torch.Tensor))] += 1
        return func(*args, **(kwargs or {}))


@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("name", METHODS)
def test_each_method_trains_and_predicts_under_each_precision(name, precision):
    method, losses, pred = _train_and_predict(name, precision)
    assert method.precision == precision
    assert all(math.isfinite(v) for step in losses for v in step.values())
    assert pred.dtype == torch.float32 and torch.isfinite(pred).all()
    assert pred.shape == ((2, 2, 12) if name in POSE_METHODS else (2, 3, 1))
    assert all(p.dtype == torch.float32 for p in _parameters(method).values())  # optimiser state too


@pytest.mark.parametrize("name", METHODS)
def test_fp32_is_repeatable_to_the_bit(name):
    a, losses_a, pred_a = _train_and_predict(name, "fp32")
    b, losses_b, pred_b = _train_and_predict(name, "fp32")
    assert losses_a == losses_b
    assert torch.equal(pred_a, pred_b)
    pa, pb = _parameters(a), _parameters(b)
    assert pa.keys() == pb.keys() and all(torch.equal(pa[k], pb[k]) for k in pa)


@pytest.mark.parametrize("name", [n for n in METHODS if n != "context-mean"])
def test_bf16_computes_in_bfloat16_and_stays_close_to_fp32(name):
    fp32, bf16 = _build(name, "fp32"), _build(name, "bf16")
    batch = _batches(name)[0]
    modes = {}
    for precision, method in (("fp32", fp32), ("bf16", bf16)):
        with _MatrixDtypes() as modes[precision]:
            method.train_step(batch)
            method.predict(batch)
    assert set(modes["fp32"].seen) == {torch.float32}
    assert modes["bf16"].seen[torch.bfloat16] > modes["bf16"].seen[torch.float32]  # fp32 islands only
    # the same first loss to bf16's precision (the weights are equal before the first step)
    first = _build(name, "fp32").train_step(batch), _build(name, "bf16").train_step(batch)
    assert first[0]["loss"] == pytest.approx(first[1]["loss"], rel=2e-2, abs=1e-3)


def test_second_order_maml_keeps_its_second_order_term_under_bf16():
    batch = _image_batch(0)
    grads = {}
    for first_order in (False, True):
        method = MAML(SPEC, {**MAML_TINY, "first_order": first_order}, precision="bf16")
        target, _ = method.meta_loss(batch)
        target.backward()
        grads[first_order] = torch.cat([p.grad.flatten() for p in method.net.parameters()])
    assert torch.isfinite(grads[False]).all()
    assert not torch.allclose(grads[False], grads[True])


@pytest.mark.parametrize("name", ["cnp-ca-mr", "maml-head", "gaml"])
def test_a_bf16_checkpoint_loads_and_predicts_the_same(name):
    method, _, pred = _train_and_predict(name, "bf16")
    buffer = io.BytesIO()
    torch.save(method.state_dict(), buffer)
    buffer.seek(0)
    again = _build(name, "bf16")
    again.load_state_dict(torch.load(buffer, weights_only=True))
    assert torch.equal(again.predict(_batches(name)[0]), pred)


@pytest.mark.parametrize("name", METHODS)
def test_an_unknown_precision_is_refused(name):
    with pytest.raises(ValueError, match="precision"):
        _build(name, "fp16")


def test_float32_runs_its_function_outside_autocast_in_float32():
    @float32
    def product(a, b):
        return a @ b

    a, b = torch.rand(4, 4), torch.rand(4, 4)
    expected = a @ b
    with torch.autocast("cpu", dtype=torch.bfloat16):
        assert (a @ b).dtype == torch.bfloat16
        assert torch.equal(product(a, b), expected)
        assert product(a.bfloat16(), b.bfloat16()).dtype == torch.float32
    assert torch.equal(product(a, b), expected)  # outside autocast: the call itself
