"""Batched k-means and mean-shift (`baselines.slots.clustering`) on point sets whose clusters are known."""

import numpy as np
import pytest
import torch

from baselines.slots.clustering import connected_components, farthest_points, kmeans, mean_shift, merge

pytestmark = pytest.mark.usefixtures("one_thread")


def blobs(centres, per=40, spread=0.05, seed=0):
    """(1, len(centres) * per, D) points around ``centres``, in order."""
    g = torch.Generator().manual_seed(seed)
    c = torch.tensor(centres, dtype=torch.float32)
    points = c.repeat_interleave(per, 0) + spread * torch.randn(len(c) * per, c.shape[1], generator=g)
    return points[None]


def as_set(centres):
    return sorted(tuple(np.round(c, 1)) for c in centres.tolist())


def test_kmeans_finds_separated_clusters_in_every_image_of_a_batch():
    a = blobs([[0, 0], [4, 0], [0, 4]])
    b = blobs([[-3, -3], [3, 3], [6, -6]], seed=1)
    centres = kmeans(torch.cat([a, b]), 3)
    assert centres.shape == (2, 3, 2)
    assert as_set(centres[0]) == as_set(torch.tensor([[0.0, 0], [4, 0], [0, 4]]))
    assert as_set(centres[1]) == as_set(torch.tensor([[-3.0, -3], [3, 3], [6, -6]]))


def test_kmeans_agrees_with_scikit_learn_on_well_separated_data():
    from sklearn.cluster import KMeans

    x = blobs([[0, 0, 0], [5, 0, 1], [0, 5, 2], [5, 5, 3]], spread=0.3)
    ours = kmeans(x, 4)[0].numpy()
    theirs = KMeans(4, n_init=10, random_state=0).fit(x[0].numpy()).cluster_centers_
    assert as_set(torch.tensor(ours)) == as_set(torch.tensor(theirs))


def test_kmeans_keeps_every_cluster_alive_with_more_centres_than_distinct_points():
    # 3 distinct points, 5 centres: Lloyd steps leave clusters empty; each is revived on a pixel
    x = torch.tensor([[[0.0], [0.0], [0.0], [1.0], [1.0], [2.0], [2.0], [2.0]]])
    centres = kmeans(x, 5)
    assert centres.shape == (1, 5, 1) and torch.isfinite(centres).all()
    assert set(centres.flatten().tolist()) == {0.0, 1.0, 2.0}


def test_kmeans_gradients_reach_the_features():
    x = blobs([[0, 0], [4, 0]]).requires_grad_()
    kmeans(x, 2).sum().backward()
    # each centre is the mean of its cluster's features: every pixel gets 1 / cluster size
    assert torch.allclose(x.grad, torch.full_like(x, 1 / 40))


def test_farthest_points_spread_over_the_clusters():
    x = blobs([[0, 0], [10, 0], [0, 10], [10, 10]], per=10)
    picked = farthest_points(x, 4)[0]
    assert sorted((picked // 10).tolist()) == [0, 1, 2, 3]  # one per cluster


def test_mean_shift_counts_the_modes_and_their_centres():
    x = blobs([[0, 0], [3, 0], [0, 3]])
    centres, valid = mean_shift(x, seeds=20, sigma=0.3, epsilon=0.5)
    assert valid.sum().item() == 3
    assert as_set(centres[0, valid[0]]) == as_set(torch.tensor([[0.0, 0], [3, 0], [0, 3]]))


def test_mean_shift_counts_vary_per_image_and_pad_the_rest():
    one = blobs([[0, 0], [0.05, 0]])  # two blobs closer than the bandwidth: one mode
    three = blobs([[0, 0], [3, 0], [0, 3]], per=80)[:, ::3][:, :80]  # 80 points, as `one`
    centres, valid = mean_shift(torch.cat([one, three]), seeds=8, sigma=0.3, epsilon=0.5)
    assert valid.sum(1).tolist() == [1, 3]
    assert centres.shape == (2, 3, 2) and (centres[0, 1:] == 0).all()


def test_a_wide_bandwidth_merges_everything_and_a_narrow_one_keeps_every_seed():
    x = blobs([[0, 0], [3, 0], [0, 3]], spread=0.5)
    assert mean_shift(x, seeds=20, sigma=50.0, epsilon=0.5)[1].sum().item() == 1
    assert mean_shift(x, seeds=20, sigma=1e-3, epsilon=1e-6)[1].sum().item() == 20


def test_connected_components_follow_chains_shorter_than_epsilon():
    # 0 - 1 - 2 are a chain of 0.8 steps (0 and 2 are 1.6 apart), 3 stands alone
    points = torch.tensor([[[0.0], [0.8], [1.6], [5.0]]])
    assert connected_components(points, 1.0).tolist() == [[0, 0, 0, 3]]
    centres, valid = merge(points, connected_components(points, 1.0))
    assert centres[0, :, 0].tolist() == pytest.approx([0.8, 5.0]) and valid.tolist() == [[True, True]]


def test_squared_distances_match_the_definition_with_their_gradients():
    from baselines.slots.clustering import _squared_distances

    x = torch.randn(2, 30, 5, dtype=torch.float64, requires_grad=True)
    c = torch.randn(2, 4, 5, dtype=torch.float64, requires_grad=True)
    direct = ((x[:, :, None] - c[:, None]) ** 2).sum(-1)
    assert torch.allclose(_squared_distances(x, c), direct)
    assert torch.autograd.gradcheck(_squared_distances, (x, c))
