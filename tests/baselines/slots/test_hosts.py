"""Slot Attention and IODINE (`baselines.slots`): training lowers the loss, predictions are masks that
sum to one, test-time slots and iterations, checkpoints, and the inits each host refuses."""

import pytest
import torch

from baselines.api import DiscoveryBatch, TaskSpec
from baselines.slots.iodine import IODINE_INITS, Iodine
from baselines.slots.slot_attention import SlotAttention

pytestmark = pytest.mark.usefixtures("one_thread")
SPEC = TaskSpec((3, 16, 16), 0)
SMALL = {"width": 4, "hidden": 8, "dim": 8, "seeds": 4, "warmup": 0}
HOSTS = [(SlotAttention, {}), (Iodine, {"latent": 4, "iterations": 2})]


def images(b=4, seed=0):
    """Two flat colours split at a random column: an easy scene."""
    g = torch.Generator().manual_seed(seed)
    x = torch.zeros(b, 3, 16, 16)
    for i in range(b):
        left, right, cut = (
            torch.rand(3, generator=g),
            torch.rand(3, generator=g),
            int(torch.randint(4, 12, (1,), generator=g)),
        )
        x[i, :, :, :cut], x[i, :, :, cut:] = left[:, None, None], right[:, None, None]
    return x


@pytest.mark.parametrize("host,extra", HOSTS)
def test_training_lowers_the_loss(host, extra):
    torch.manual_seed(0)
    method = host(SPEC, {**SMALL, **extra, "slots": 2, "lr": 3e-3})
    batch = DiscoveryBatch(images())
    first = method.train_step(batch)["loss"]
    for _ in range(15):
        last = method.train_step(batch)["loss"]
    assert last < first


@pytest.mark.parametrize("host,extra", HOSTS)
@pytest.mark.parametrize("init", ["random", "kmeans", "pw", "meanshift"])
def test_predictions_are_masks_summing_to_one_and_a_reconstruction(host, extra, init):
    torch.manual_seed(0)
    method = host(SPEC, {**SMALL, **extra, "init": init, "slots": 3})
    method.train_step(DiscoveryBatch(images()))
    pred = method.predict(DiscoveryBatch(images(2, seed=1), slots=5, iterations=1))
    s = pred.masks.shape[1]
    assert pred.reconstruction.shape == (2, 3, 16, 16) and pred.masks.shape == (2, s, 16, 16)
    assert torch.allclose(pred.masks.sum(1), torch.ones(2, 16, 16), atol=1e-5)
    expected = {"kmeans": 3, "meanshift": None}.get(
        init, 5
    )  # kmeans' weights fix K; mean-shift finds its own
    assert (pred.slots == expected).all() if expected else (1 <= pred.slots).all() and (pred.slots <= 4).all()


@pytest.mark.parametrize("host,extra", HOSTS)
def test_predict_is_deterministic_and_leaves_the_training_stream_alone(host, extra):
    torch.manual_seed(0)
    method = host(SPEC, {**SMALL, **extra})
    batch = DiscoveryBatch(images())
    state = torch.get_rng_state()
    a, b = method.predict(batch), method.predict(batch)
    assert torch.equal(a.masks, b.masks) and torch.equal(torch.get_rng_state(), state)


@pytest.mark.parametrize("host,extra", HOSTS)
def test_a_checkpoint_restores_the_same_predictions_and_schedule(host, extra):
    torch.manual_seed(0)
    method = host(SPEC, {**SMALL, **extra, "init": "kmeans-shared"})
    method.train_step(DiscoveryBatch(images()))
    state = method.state_dict()
    other = host(SPEC, {**SMALL, **extra, "init": "kmeans-shared"})
    other.load_state_dict(state)
    batch = DiscoveryBatch(images(2, seed=3))
    assert torch.equal(method.predict(batch).reconstruction, other.predict(batch).reconstruction)
    assert other.schedule.last_epoch == method.schedule.last_epoch == 1


def test_iodine_refuses_the_direct_inits_saying_why():
    from baselines import hyperparameters

    for init in ("kmeans-direct", "meanshift-direct"):
        assert init not in IODINE_INITS
        with pytest.raises(ValueError, match="two Gaussian parameters"):
            hyperparameters.check("iodine", Iodine.defaults, Iodine.rules, {"init": init})


def test_the_learning_rate_warms_up_then_decays():
    method = SlotAttention(SPEC, {**SMALL, "warmup": 4, "half_life": 10, "lr": 1.0})
    rates = []
    for _ in range(8):
        rates.append(method.opt.param_groups[0]["lr"])
        method.opt.step()  # no gradients: the parameters stay; the schedule moves
        method.schedule.step()
    assert rates[:4] == pytest.approx([0.25, 0.5 * 0.5**0.1, 0.75 * 0.5**0.2, 0.5**0.3])
    assert rates[7] == pytest.approx(0.5**0.7)


def test_images_the_decoder_cannot_make_are_refused():
    with pytest.raises(ValueError, match="multiple of 8"):
        SlotAttention(TaskSpec((3, 20, 20), 0), SMALL)


@pytest.mark.parametrize("host,extra", HOSTS)
def test_the_full_resolution_broadcast_decoder_takes_any_size_and_trains(host, extra):
    torch.manual_seed(0)
    hparams = {**SMALL, **extra, "slots": 2, "lr": 3e-3, "decoder": "broadcast"}
    method = host(TaskSpec((3, 12, 14), 0), hparams)
    assert not any(isinstance(m, torch.nn.ConvTranspose2d) for m in method.net.decoder.modules())
    batch = DiscoveryBatch(images()[:, :, 2:14, 1:15].contiguous())
    first = method.train_step(batch)["loss"]
    for _ in range(15):
        last = method.train_step(batch)["loss"]
    assert last < first
    assert method.predict(batch).masks.shape == (4, 2, 12, 14)


@pytest.mark.parametrize("host,extra", HOSTS)
def test_bf16_trains_and_predicts_in_float32(host, extra):
    torch.manual_seed(0)
    method = host(SPEC, {**SMALL, **extra, "init": "meanshift"}, precision="bf16")
    assert torch.isfinite(torch.tensor(method.train_step(DiscoveryBatch(images()))["loss"]))
    pred = method.predict(DiscoveryBatch(images(2)))
    assert pred.reconstruction.dtype == pred.masks.dtype == torch.float32
