"""Segmentation and clustering scores: ARI and fg-ARI on masks, and clustering indices on features.

Masks come in either of two forms (true and predicted may differ):

- integer label maps, (H, W) for one image or (B, H, W) for a batch;
- one-hot or soft masks, (B, K, H, W), turned into labels by an argmax over K (ties go to the
  lower index).

As in the multi-object literature (Greff et al., 2019; Locatello et al., 2020), the background is
the first entity of the true masks: label 0, or mask 0 along K. ARI and fg-ARI are computed per
image; a table reports their mean over images.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

# Label ranges up to this many values are used as they are; wider ones are renumbered first.
DIRECT_LABELS = 256


def _labels(masks: ArrayLike, name: str) -> tuple[NDArray[np.int64], bool]:
    """(B, H*W) integer labels of a label map or a mask stack, and whether one image was given."""
    a = np.asarray(masks)
    if a.ndim == 4:
        a = np.argmax(a, axis=1)
    elif a.ndim in (2, 3):
        if not (np.issubdtype(a.dtype, np.integer) or a.dtype == bool):
            raise ValueError(f"{name}: a label map must be integer, got {a.dtype} (masks are (B, K, H, W))")
    else:
        raise ValueError(f"{name} must be (H, W) or (B, H, W) labels or (B, K, H, W) masks, got {a.shape}")
    single = a.ndim == 2
    return a.reshape(1 if single else len(a), -1).astype(np.int64), single


def _compact(labels: NDArray[np.int64]) -> tuple[NDArray[np.int64], int]:
    """Labels as 0..K-1 (gaps allowed; an empty label adds nothing to a contingency table) and K."""
    lo, hi = int(labels.min()), int(labels.max())
    if lo >= 0 and hi < DIRECT_LABELS:
        return labels, hi + 1
    ids, inverse = np.unique(labels, return_inverse=True)
    return inverse.reshape(labels.shape), len(ids)


def _ari_rows(true: NDArray[np.int64], pred: NDArray[np.int64],
              keep: NDArray[np.bool_] | None = None) -> NDArray[np.float64]:
    """ARI of each row of (B, P) label arrays, counting only pixels where ``keep`` is true.

    One contingency table per row, built for the whole batch by a single bincount; then the pair
    counts of scikit-learn's ``pair_confusion_matrix`` and its formula, so that the results and
    the edge cases agree with ``adjusted_rand_score`` on each row.
    """
    if true.shape != pred.shape:
        raise ValueError(f"true and predicted masks cover different pixels: {true.shape} vs {pred.shape}")
    batch = len(true)
    if true.size == 0:
        return np.full(batch, np.nan)
    true, k_true = _compact(true)
    pred, k_pred = _compact(pred)
    cell = (np.arange(batch)[:, None] * k_true + true) * k_pred + pred
    cells = cell.ravel() if keep is None else cell[keep]
    table = np.bincount(cells, minlength=batch * k_true * k_pred).reshape(batch, k_true, k_pred)
    n = table.sum(axis=(1, 2))
    sum_squares = (table * table).sum(axis=(1, 2))
    # ordered pairs of distinct pixels: together in both, only in pred, only in true, in neither
    both = (sum_squares - n).astype(np.float64)
    only_pred = ((table.sum(axis=1) ** 2).sum(axis=1) - sum_squares).astype(np.float64)
    only_true = ((table.sum(axis=2) ** 2).sum(axis=1) - sum_squares).astype(np.float64)
    neither = n.astype(np.float64) ** 2 - only_pred - only_true - sum_squares
    perfect = (only_pred == 0) & (only_true == 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        ari = 2.0 * (both * neither - only_true * only_pred) / (
            (both + only_true) * (only_true + neither) + (both + only_pred) * (only_pred + neither))
    ari = np.where(perfect, 1.0, ari)
    return np.where(n == 0, np.nan, ari)


def ari(true_masks: ArrayLike, pred_masks: ArrayLike) -> float | NDArray[np.float64]:
    """Adjusted Rand index (Hubert and Arabie, 1985) of each image's predicted segmentation.

    ARI = (RI - E[RI]) / (max RI - E[RI]) over pairs of pixels, in [-1, 1] (~0 for a random
    labelling, 1 for the same partition up to renaming). Edge cases as scikit-learn's
    ``adjusted_rand_score``: identical partitions, including one segment in both and one pixel,
    score 1.0. Returns a float for one (H, W) image, else a (B,) array.
    """
    true, single = _labels(true_masks, "true_masks")
    pred, _ = _labels(pred_masks, "pred_masks")
    scores = _ari_rows(true, pred)
    return float(scores[0]) if single else scores


def fg_ari(true_masks: ArrayLike, pred_masks: ArrayLike) -> float | NDArray[np.float64]:
    """Foreground ARI: `ari` over only the pixels whose true label is not the background (0).

    The object-discovery convention (Greff et al., 2019): it scores how well objects are told apart,
    whatever the prediction does with the background. An image without foreground pixels has no
    pixel pairs and gets NaN (undefined; average with ``np.nanmean``), where scikit-learn would
    return 1.0 for the empty labelling. One foreground pixel scores 1.0, as in scikit-learn.
    """
    true, single = _labels(true_masks, "true_masks")
    pred, _ = _labels(pred_masks, "pred_masks")
    scores = _ari_rows(true, pred, keep=true != 0)
    return float(scores[0]) if single else scores


def cluster_ari(labels_true: ArrayLike, labels_pred: ArrayLike) -> float:
    """ARI between a clustering and reference classes of N items (e.g. latent task representations
    vs object categories, thesis Table 3.11); labels (N,), any integers."""
    true = np.asarray(labels_true).reshape(1, -1).astype(np.int64)
    pred = np.asarray(labels_pred).reshape(1, -1).astype(np.int64)
    return float(_ari_rows(true, pred)[0])


def mutual_information(labels_true: ArrayLike, labels_pred: ArrayLike) -> float:
    """Mutual information between two labellings of N items, in nats (scikit-learn's
    ``mutual_info_score``; unnormalised, at most the entropy of either labelling)."""
    from sklearn.metrics import mutual_info_score

    return float(mutual_info_score(np.ravel(labels_true), np.ravel(labels_pred)))


def silhouette(features: ArrayLike, labels: ArrayLike, metric: str = "euclidean") -> float:
    """Mean silhouette coefficient (b - a) / max(a, b) of features (N, D) under cluster labels (N,),
    in [-1, 1], higher is better (scikit-learn's ``silhouette_score``; needs 2 <= clusters < N)."""
    from sklearn.metrics import silhouette_score

    return float(silhouette_score(np.asarray(features), np.ravel(labels), metric=metric))


def calinski_harabasz(features: ArrayLike, labels: ArrayLike) -> float:
    """Calinski-Harabasz index: between- over within-cluster dispersion, each divided by its degrees
    of freedom; >= 0, higher is better (scikit-learn's ``calinski_harabasz_score``)."""
    from sklearn.metrics import calinski_harabasz_score

    return float(calinski_harabasz_score(np.asarray(features), np.ravel(labels)))


def davies_bouldin(features: ArrayLike, labels: ArrayLike) -> float:
    """Davies-Bouldin index: the mean over clusters of the largest (s_i + s_j) / d_ij; >= 0, lower is
    better (scikit-learn's ``davies_bouldin_score``)."""
    from sklearn.metrics import davies_bouldin_score

    return float(davies_bouldin_score(np.asarray(features), np.ravel(labels)))
