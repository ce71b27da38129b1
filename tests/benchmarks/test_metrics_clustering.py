import numpy as np
import pytest
from sklearn.metrics import adjusted_rand_score

from benchmarks.metrics import clustering


def _one_hot(labels: np.ndarray, k: int) -> np.ndarray:
    """(B, H, W) labels -> (B, K, H, W) masks."""
    return np.moveaxis(np.eye(k)[labels], -1, 1)


def test_known_two_by_two_segmentation():
    true = np.array([[0, 0], [1, 1]])
    # rows vs columns: no pair agrees beyond chance; ARI = (0 - 2/3) / (2 - 2/3)
    assert clustering.ari(true, np.array([[0, 1], [0, 1]])) == pytest.approx(-0.5)
    assert clustering.ari(true, np.array([[7, 7], [3, 3]])) == 1.0  # same partition, other names
    assert clustering.ari(true, np.array([[0, 0], [0, 1]])) == pytest.approx(
        adjusted_rand_score([0, 0, 1, 1], [0, 0, 0, 1]))


def test_edge_cases_follow_scikit_learn():
    assert clustering.ari(np.zeros((3, 3), int), np.full((3, 3), 5)) == 1.0  # one segment in both
    all_different = np.arange(4).reshape(2, 2)
    assert clustering.ari(all_different, all_different[::-1]) == 1.0
    assert adjusted_rand_score([0, 0, 0], [0, 1, 2]) == 0.0
    assert clustering.ari(np.zeros((1, 3), int), np.arange(3).reshape(1, 3)) == 0.0
    assert clustering.ari(np.array([[4]]), np.array([[2]])) == 1.0


def test_batched_ari_matches_scikit_learn_on_flattened_masks():
    rng = np.random.default_rng(0)
    true = rng.integers(0, 5, (16, 12, 10))
    pred = rng.integers(0, 4, (16, 12, 10))
    pred[:4] = true[:4]  # some perfect, some partial and some random predictions
    pred[4:8] = np.where(rng.random((4, 12, 10)) < 0.8, true[4:8], pred[4:8])
    true[8] = 3
    scores = clustering.ari(true, pred)
    reference = [adjusted_rand_score(t.ravel(), p.ravel()) for t, p in zip(true, pred, strict=True)]
    assert scores.shape == (16,)
    np.testing.assert_allclose(scores, reference, rtol=1e-12, atol=1e-14)


def test_soft_and_one_hot_masks_give_the_label_map_scores():
    rng = np.random.default_rng(1)
    true = rng.integers(0, 4, (6, 9, 9))
    pred = np.where(rng.random((6, 9, 9)) < 0.7, true, rng.integers(0, 6, (6, 9, 9)))
    soft = _one_hot(pred, 6) + rng.uniform(0, 0.4, (6, 6, 9, 9))  # argmax unchanged
    expected = clustering.ari(true, pred)
    np.testing.assert_allclose(clustering.ari(_one_hot(true, 4), soft), expected, rtol=1e-12)
    np.testing.assert_allclose(clustering.ari(true, soft), expected, rtol=1e-12)


def test_wide_and_negative_labels_are_renumbered():
    rng = np.random.default_rng(2)
    true = rng.integers(0, 3, (4, 8, 8))
    pred = rng.integers(0, 3, (4, 8, 8))
    expected = clustering.ari(true, pred)
    np.testing.assert_allclose(clustering.ari(true * 1000 - 7, pred - 1), expected, rtol=1e-12)


def test_fg_ari_ignores_the_background():
    true = np.array([[0, 0, 1], [0, 2, 2]])
    pred = np.array([[5, 5, 5], [5, 6, 6]])  # background merged into object 1, objects apart
    assert clustering.fg_ari(true, pred) == 1.0
    assert clustering.ari(true, pred) < 1.0
    wrong = np.array([[0, 0, 4], [0, 4, 3]])  # splits object 2
    fg = true.ravel() != 0
    assert clustering.fg_ari(true, wrong) == pytest.approx(
        adjusted_rand_score(true.ravel()[fg], wrong.ravel()[fg]))


def test_batched_fg_ari_matches_scikit_learn_on_foreground_pixels():
    rng = np.random.default_rng(3)
    true = rng.integers(0, 5, (10, 16, 16))
    true[:, :6] = 0  # a background band
    pred = np.where(rng.random(true.shape) < 0.75, true, rng.integers(0, 5, true.shape))
    scores = clustering.fg_ari(_one_hot(true, 5), pred)
    reference = [adjusted_rand_score(t[t != 0], p[t != 0]) for t, p in zip(true, pred, strict=True)]
    np.testing.assert_allclose(scores, reference, rtol=1e-12, atol=1e-14)


def test_fg_ari_is_undefined_without_foreground():
    true = np.zeros((2, 4, 4), int)
    true[1, 0, 0] = 1
    scores = clustering.fg_ari(true, np.zeros((2, 4, 4), int))
    assert np.isnan(scores[0]) and scores[1] == 1.0


def test_mask_input_errors():
    with pytest.raises(ValueError):
        clustering.ari(np.zeros((2, 2)), np.zeros((2, 2), int))  # float label map
    with pytest.raises(ValueError):
        clustering.ari(np.zeros((2, 3, 3), int), np.zeros((2, 3, 4), int))


def test_cluster_ari_and_mutual_information():
    assert clustering.cluster_ari([0, 0, 1, 1], [1, 1, 0, 0]) == 1.0
    assert clustering.cluster_ari([0, 0, 1, 1], [0, 1, 0, 1]) == pytest.approx(-0.5)
    assert clustering.mutual_information([0, 0, 1, 1], [1, 1, 0, 0]) == pytest.approx(np.log(2))
    assert clustering.mutual_information([0, 0, 1, 1], [0, 1, 0, 1]) == pytest.approx(0, abs=1e-15)


def test_cluster_indices_on_a_hand_computed_example():
    features = np.array([[0.0], [1.0], [10.0], [11.0]])
    labels = [0, 0, 1, 1]
    # silhouette (b - a) / max(a, b) per point: a = 1 for all, b = 10.5, 9.5, 9.5, 10.5
    assert clustering.silhouette(features, labels) == pytest.approx((9.5 / 10.5 + 8.5 / 9.5) / 2)
    # between-cluster dispersion 100 over 1 dof, within 1 over 2 dof
    assert clustering.calinski_harabasz(features, labels) == pytest.approx(200)
    # mean distance to centroid 0.5 in each, centroids 10 apart
    assert clustering.davies_bouldin(features, labels) == pytest.approx(0.1)
