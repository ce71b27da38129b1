"""The slot initialisations (`baselines.slots.inits`): shapes, slot counts, Eq. 6.1-6.3, symmetry."""

import math

import pytest
import torch

from baselines.slots import inits
from baselines.slots.inits import INITS, PseudoweightsInit, build, slot_codes

pytestmark = pytest.mark.usefixtures("one_thread")
D = 8


def features(b=2, n=64, seed=0):
    return torch.randn(b, n, D, generator=torch.Generator().manual_seed(seed))


@pytest.mark.parametrize("name", INITS)
def test_every_init_gives_k_slots_or_a_test_time_count(name):
    torch.manual_seed(0)
    init = build(name, 3, D, D, hidden=16, host_samples=True, seeds=6, sigma=0.5, epsilon=0.5)
    z, valid = init(features())
    if name.startswith("meanshift"):
        assert 1 <= z.shape[1] <= 6 and valid.any(1).all()
    else:
        assert z.shape == (2, 3, D) and valid.all()
    z, valid = init(features(), slots=5)
    expected = 3 if name in inits.FIXED_COUNT else (z.shape[1] if name.startswith("meanshift") else 5)
    assert z.shape[1] == expected and torch.isfinite(z).all()


def test_direct_inits_are_the_centres_and_refuse_another_slot_size():
    x = features()
    torch.manual_seed(1)
    z, _ = build("kmeans-direct", 3, D, D, 16, True)(x)
    torch.manual_seed(1)
    assert torch.equal(z, inits.kmeans(x, 3))
    with pytest.raises(ValueError, match="direct"):
        build("kmeans-direct", 3, D, 2 * D, 16, False)
    with pytest.raises(ValueError, match="direct"):
        build("meanshift-direct", 3, D, 2 * D, 16, False)
    with pytest.raises(ValueError, match="choose from: random, kmeans"):
        build("spectral", 3, D, D, 16, True)


def test_slot_codes_are_eq_6_1():
    codes = slot_codes(3, 4)  # D' = 2: (sin(pi k / 2), cos(pi k / 2), sin(pi k), cos(pi k))
    for k in (1, 2, 3):
        expected = [
            math.sin(math.pi * k / 2),
            math.cos(math.pi * k / 2),
            math.sin(math.pi * k),
            math.cos(math.pi * k),
        ]
        assert codes[k - 1].tolist() == pytest.approx(expected, abs=1e-6)


def test_pseudoweights_are_a_softmax_over_centres_and_invariant_to_their_order(monkeypatch):
    torch.manual_seed(0)
    init = PseudoweightsInit(3, D, D, hidden=16)
    centres = torch.randn(2, 6, D)
    order = torch.randperm(6)
    calls = iter([centres, centres[:, order]])
    monkeypatch.setattr(inits, "kmeans", lambda x, m: next(calls))
    z, _ = init(features())
    z_permuted, _ = init(features())
    assert torch.allclose(z, z_permuted, atol=1e-6)  # Eq. 6.3 sums over the centres
    # each slot lies in the per-dimension hull of the centres (weights in [0, 1] summing to 1, Eq. 6.2)
    assert (z <= centres.max(1, keepdim=True).values + 1e-6).all()
    assert (z >= centres.min(1, keepdim=True).values - 1e-6).all()


def test_shared_maps_are_equivariant_to_the_centres_order(monkeypatch):
    torch.manual_seed(0)
    init = build("kmeans-shared", 4, D, D, 16, True)
    centres = torch.randn(1, 4, D)
    order = torch.tensor([2, 0, 3, 1])
    calls = iter([centres, centres[:, order]])
    monkeypatch.setattr(inits, "kmeans", lambda x, m: next(calls))
    z, _ = init(features(1))
    assert torch.allclose(init(features(1))[0], z[:, order])


def test_the_random_init_samples_for_slot_attention_and_is_lambda_0_for_iodine():
    torch.manual_seed(0)
    sampled, _ = build("random", 4, D, D, 16, True)(features())
    assert not torch.allclose(sampled[:, 0], sampled[:, 1])
    init = build("random", 4, D, 2 * D, 16, False)
    lam, _ = init(features(), slots=6)
    assert lam.shape == (2, 6, 2 * D) and (lam == init.mu).all()
