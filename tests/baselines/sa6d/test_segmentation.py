"""The base segmentor's loss, the vMF mean-shift and the online self-adaptation (Eq. 5.1)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from baselines.sa6d import adaptation
from baselines.sa6d.meanshift import vmf_mean_shift
from baselines.sa6d.segmentor import UCNSegmentor, ucn_loss
from benchmarks.metrics.clustering import ari


def _three_blobs(noise: float = 0.05) -> tuple[torch.Tensor, np.ndarray]:
    """(4, 12, 12) unit embeddings of three regions around orthogonal directions, and the labels."""
    labels = np.zeros((12, 12), np.int64)
    labels[:, 4:8], labels[:, 8:] = 1, 2
    gen = torch.Generator().manual_seed(0)
    centres = torch.eye(4)[:3]
    e = centres[torch.from_numpy(labels)] + noise * torch.randn(12, 12, 4, generator=gen)
    return F.normalize(e, dim=-1).permute(2, 0, 1), labels


def test_mean_shift_finds_the_instances_and_skips_pixels_without_depth():
    embeddings, labels = _three_blobs()
    valid = torch.ones(12, 12, dtype=torch.bool)
    valid[0, 0] = False
    found = vmf_mean_shift(embeddings, valid)
    assert found[0, 0] == -1
    assert ari(labels[valid.numpy()][None], found[valid.numpy()][None]) == pytest.approx(1.0)


def test_the_metric_loss_prefers_embeddings_that_separate_the_instances(one_thread):
    good, labels = _three_blobs(0.0)
    bad = F.normalize(torch.randn(4, 12, 12, generator=torch.Generator().manual_seed(1)), dim=0)
    valid = torch.ones(1, 12, 12, dtype=torch.bool)
    lab = torch.from_numpy(labels)[None]
    intra, inter = ucn_loss(good[None], lab, valid)
    assert float(intra) == 0.0 and float(inter) == 0.0  # one direction each, orthogonal (d = 0.5)
    bad_intra, _ = ucn_loss(bad[None], lab, valid)
    assert float(bad_intra) > 0.01
    net = UCNSegmentor(4, 4)
    out = net(torch.rand(2, 3, 16, 20), torch.rand(2, 3, 16, 20))
    assert out.shape == (2, 4, 16, 20) and torch.allclose(out.norm(dim=1), torch.ones(2, 16, 20), atol=1e-5)
    loss = sum(ucn_loss(out, torch.randint(0, 3, (2, 16, 20)), torch.ones(2, 16, 20, dtype=torch.bool)))
    loss.backward()
    assert all(p.grad is not None for p in net.parameters())


def test_info_nce_is_eq_5_1_summed_over_the_ordered_positive_pairs():
    p = torch.tensor([[1.0, 0.0], [0.6, 0.8]])
    n = torch.tensor([[0.0, 1.0]])
    tau = 0.07
    s = lambda a, b: float(a @ b) / tau  # noqa: E731  (unit vectors: cosine = dot product)
    expected = 0.0
    for i, j in ((0, 1), (1, 0)):
        expected -= np.log(np.exp(s(p[i], p[j])) / (np.exp(s(p[i], p[j])) + np.exp(s(p[i], n[0]))))
    assert float(adaptation.info_nce(p, n, tau)) == pytest.approx(expected, rel=1e-5)


def test_positives_are_the_segments_under_the_reprojected_centres():
    segments = np.zeros((2, 10, 10), np.int64)
    segments[0, 2:5, 6:9] = 3
    K = np.array([[10.0, 0, 5], [0, 10.0, 5], [0, 0, 1]])
    t = np.array([[0.2, -0.15, 1.0], [5.0, 0.0, 1.0]])  # (7, 3.5) -> pixel (7, 4); the second outside
    assert adaptation.positive_segments(segments, np.stack([K, K]), t).tolist() == [3, -1]


def test_the_nearest_rule_picks_the_segment_around_the_centre_in_3d_not_the_one_under_its_pixel():
    # a ring-shaped object (segment 1) around its centre: the centre's pixel shows the floor behind
    # (segment 0, 1 m further away); an occluder (segment 2) sits 0.5 m in front of one corner
    segments = np.zeros((1, 10, 10), np.int64)
    segments[0, 2:8, 2:8] = 1
    segments[0, 4:6, 4:6] = 0
    segments[0, 0:2, 0:3] = 2
    K = np.array([[10.0, 0, 5], [0, 10.0, 5], [0, 0, 1]])
    t = np.array([[0.0, 0.0, 1.0]])
    v, u = np.mgrid[:10, :10]
    z = np.where(segments[0] == 1, 1.0, np.where(segments[0] == 2, 0.5, 2.0))
    xyz = np.stack([(u - 5) * z / 10, (v - 5) * z / 10, z])[None]
    assert adaptation.positive_segments(segments, K[None], t).tolist() == [0]  # the floor
    assert adaptation.positive_segments(segments, K[None], t, "nearest", xyz).tolist() == [1]
    assert adaptation.positive_segments(segments, K[None], -t, "nearest", xyz).tolist() == [-1]


def test_adaptation_lowers_the_loss_and_stops_below_the_threshold(one_thread):
    torch.manual_seed(0)
    net = UCNSegmentor(4, 4)
    rgb, xyz = torch.rand(3, 3, 12, 12), torch.rand(3, 3, 12, 12) + 0.5
    segments = torch.zeros(3, 12, 12, dtype=torch.int64)
    segments[:, :, 6:] = 1
    positive = np.array([1, 1, 1])
    first = adaptation.adapt(net, rgb, xyz, segments, positive, 0.07, 1e-2, 0.0, 1)
    result = adaptation.adapt(net, rgb, xyz, segments, positive, 0.07, 1e-2, 0.0, 40)
    assert result.loss < first.loss and result.iterations == 40
    stopped = adaptation.adapt(net, rgb, xyz, segments, positive, 0.07, 1e-2, 1e9, 40)
    assert stopped.iterations == 1  # the loss is below a huge threshold at once
    seg, ratio = adaptation.query_segment(net(rgb[:1], xyz[:1]), segments[:1], result.target)
    assert seg == 1 and ratio > 1


def test_head_only_adaptation_trains_the_embedding_head_alone(one_thread):
    torch.manual_seed(0)
    net = UCNSegmentor(4, 4)
    before = {k: v.clone() for k, v in net.state_dict().items()}
    rgb, xyz = torch.rand(3, 3, 12, 12), torch.rand(3, 3, 12, 12) + 0.5
    segments = torch.zeros(3, 12, 12, dtype=torch.int64)
    segments[:, :, 6:] = 1
    result = adaptation.adapt(net, rgb, xyz, segments, np.array([1, 1, 1]), 0.07, 1e-2, 0.0, 5, "head")
    changed = {k for k, v in net.state_dict().items() if not torch.equal(v, before[k])}
    assert result.iterations == 5 and changed == {"head.weight", "head.bias"}
