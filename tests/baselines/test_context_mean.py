import math

import torch

from baselines.api import Batch, TaskSpec
from baselines.context_mean import ContextMean, context_mean


def _batch(context_y, targets=2):
    b, k, d = context_y.shape
    x = torch.zeros(b, k, 1, 4, 4)
    return Batch(x, context_y, torch.zeros(b, targets, 1, 4, 4), torch.zeros(b, targets, d))


def test_vector_mean_is_broadcast_to_every_target():
    y = torch.tensor([[[1.0, 2.0], [3.0, 6.0]], [[0.0, 0.0], [10.0, -4.0]]])
    pred = ContextMean(TaskSpec((1, 4, 4), 2)).predict(_batch(y, targets=3))
    assert pred.shape == (2, 3, 2)
    assert torch.allclose(pred[0], torch.tensor([2.0, 4.0]).expand(3, 2))
    assert torch.allclose(pred[1], torch.tensor([5.0, -2.0]).expand(3, 2))


def test_angles_use_the_circular_mean():
    y = torch.tensor([[[math.radians(350.0)], [math.radians(10.0)]]])
    got = context_mean(y, "angle", 2 * math.pi)
    assert abs(math.degrees(float(got)) % 360.0) < 1e-4 or abs(math.degrees(float(got)) - 360.0) < 1e-4
    y = torch.tensor([[[0.0], [math.pi / 2]]])
    assert math.isclose(float(context_mean(y, "angle")), math.pi / 4, rel_tol=1e-6)


def test_binary_outcomes_use_the_majority():
    y = torch.tensor([[[1.0], [1.0], [0.0]], [[0.0], [0.0], [1.0]]])
    assert context_mean(y, "binary").flatten().tolist() == [1.0, 0.0]


def test_no_hyperparameters_and_empty_state():
    method = ContextMean(TaskSpec((1, 4, 4), 1))
    assert method.state_dict() == {}
    try:
        ContextMean(TaskSpec((1, 4, 4), 1), {"lr": 1.0})
    except ValueError as exc:
        assert "lr" in str(exc)
    else:
        raise AssertionError("an unknown hyperparameter was accepted")


def test_quaternions_are_sign_aligned_before_averaging():
    q = torch.tensor([[[1.0, 0.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]])
    got = context_mean(q, "quaternion")[0]
    expected = torch.tensor([2.0, 1.0, 0.0, 0.0]) / 5**0.5
    assert torch.allclose(got, expected, atol=1e-6) and abs(float(got.norm()) - 1) < 1e-6
