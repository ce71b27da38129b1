"""GAML's geometry: rigid fitting (Eq. 4.6), mean-shift voting, the keypoint graph, pixel sampling,
losses, and the voting + fitting pipeline fed with ground-truth offsets."""

import pytest
import torch

from baselines.gaml.decoders import keypoint_graph
from baselines.gaml.extractor import sample_at_pixels
from baselines.gaml.losses import focal_loss, offset_l1
from baselines.gaml.pose import keypoint_diameter, pose_from_offsets
from baselines.gaml.rigid import rigid_fit
from baselines.gaml.voting import KERNELS, mean_shift
from tests.baselines.gaml.boxes import box_batch, random_rotations


def _residual(rotation, translation, source, target):
    return ((source @ rotation.transpose(-1, -2) + translation[..., None, :] - target) ** 2).sum((-1, -2))


def test_rigid_fit_recovers_a_random_pose_from_noiseless_keypoints():
    g = torch.Generator().manual_seed(0)
    source = torch.randn(5, 9, 3, generator=g, dtype=torch.float64)
    rotation = random_rotations(5, g).double()
    translation = torch.randn(5, 3, generator=g, dtype=torch.float64)
    target = source @ rotation.transpose(-1, -2) + translation[:, None]
    r, t = rigid_fit(source, target)
    assert torch.allclose(r, rotation, atol=1e-10) and torch.allclose(t, translation, atol=1e-10)
    # weights: the inliers alone decide when the outliers weigh nothing
    corrupted = target.clone()
    corrupted[:, :3] += 10.0
    r, t = rigid_fit(source, corrupted, torch.tensor([0.0] * 3 + [1.0] * 6, dtype=torch.float64))
    assert torch.allclose(r, rotation, atol=1e-10) and torch.allclose(t, translation, atol=1e-10)


def test_rigid_fit_returns_the_best_rotation_when_the_best_orthogonal_map_is_a_reflection():
    g = torch.Generator().manual_seed(1)
    source = torch.randn(9, 3, generator=g, dtype=torch.float64) * torch.tensor([3.0, 2.0, 1.0],
                                                                                dtype=torch.float64)
    mirror = torch.diag(torch.tensor([1.0, 1.0, -1.0], dtype=torch.float64))
    target = source @ (random_rotations(1, g)[0].double() @ mirror).T
    r, t = rigid_fit(source, target)
    assert torch.allclose(r.T @ r, torch.eye(3, dtype=torch.float64), atol=1e-10)
    assert torch.linalg.det(r) == pytest.approx(1.0)
    # no rotation does better (the least-squares translation of each is the centroid difference)
    trials = random_rotations(20000, g).double()
    shift = target.mean(0) - source.mean(0) @ trials.transpose(-1, -2)
    best_trial = _residual(trials, shift, source, target).min()
    assert _residual(r, t, source, target) <= best_trial + 1e-9


@pytest.mark.parametrize("kernel", KERNELS)
def test_mean_shift_finds_the_mode_of_a_cluster_among_outliers(kernel):
    g = torch.Generator().manual_seed(2)
    mode = torch.tensor([0.1, -0.2, 0.6])
    cluster = mode + 0.004 * torch.randn(2, 9, 60, 3, generator=g)
    outliers = torch.rand(2, 9, 40, 3, generator=g) - 0.5 + torch.tensor([0.0, 0.0, 0.6])
    candidates = torch.cat([cluster, outliers], 2)
    found = mean_shift(candidates, torch.ones(2, 9, 100), 0.02, kernel)
    assert found.shape == (2, 9, 3)
    assert (found - mode).norm(dim=-1).max() < 0.003
    assert (candidates.mean(2) - mode).norm(dim=-1).min() > 0.05  # the plain mean is far off


def test_mean_shift_ignores_candidates_of_weight_zero():
    g = torch.Generator().manual_seed(3)
    big = torch.tensor([0.0, 0.0, 0.5]) + 0.003 * torch.randn(80, 3, generator=g)
    small = torch.tensor([0.3, 0.0, 0.5]) + 0.003 * torch.randn(20, 3, generator=g)
    weights = torch.cat([torch.zeros(80), torch.ones(20)])
    found = mean_shift(torch.cat([big, small]), weights, 0.02)
    assert (found - torch.tensor([0.3, 0.0, 0.5])).norm() < 0.003


@pytest.mark.parametrize("k", [3, 8])
def test_keypoint_graph_links_each_keypoint_to_its_k_nearest_others(k):
    g = torch.Generator().manual_seed(4)
    keypoints = torch.randn(3, 9, 3, generator=g)
    graph = keypoint_graph(keypoints, k)
    assert graph.shape == (3, 9, k)
    own = torch.arange(9).view(1, 9, 1)
    assert not (graph == own).any()
    assert all(len(set(row.tolist())) == k for row in graph.flatten(0, 1))
    for b in range(3):
        for u in range(9):
            others = [v for v in range(9) if v != u]
            nearest = sorted(others, key=lambda v: float((keypoints[b, u] - keypoints[b, v]).norm()))[:k]
            assert set(graph[b, u].tolist()) == set(nearest)
    with pytest.raises(ValueError):
        keypoint_graph(keypoints, 9)


def test_sample_at_pixels_reads_each_points_pixel_from_a_coarser_map():
    fmap = torch.arange(16.0).view(1, 1, 4, 4)  # a 16 x 16 image's features at 1/4 resolution
    pixels = torch.tensor([[0 * 16 + 0, 5 * 16 + 9, 15 * 16 + 15, 10 * 16 + 1]])  # v * W + u
    values = sample_at_pixels(fmap.repeat_interleave(4, 2).repeat_interleave(4, 3), pixels, 16, 16)
    assert values[0, :, 0].tolist() == [0.0, 6.0, 15.0, 8.0]  # full resolution: exact cells
    coarse = sample_at_pixels(fmap, pixels, 16, 16)[0, :, 0]
    # (u, v) = (9, 5) is the map's point (2.375, 1.375) - 0.5 -> bilinear between cells 5, 6, 9, 10
    assert coarse[1].item() == pytest.approx(4 * 0.875 + 1.875)


def test_focal_loss_is_cross_entropy_at_gamma_0_and_down_weights_easy_points():
    logits = torch.tensor([3.0, -1.0, 0.5, -4.0])
    seg = torch.tensor([1.0, 1.0, 0.0, 0.0])
    bce = torch.nn.functional.binary_cross_entropy_with_logits(logits, seg)
    assert focal_loss(logits, seg, 0.0).item() == pytest.approx(bce.item(), rel=1e-6)
    p_t = torch.sigmoid(torch.tensor([3.0, -1.0, -0.5, 4.0]))
    expected = (-((1 - p_t) ** 2) * p_t.log()).mean()
    assert focal_loss(logits, seg).item() == pytest.approx(expected.item(), rel=1e-6)


def test_offset_l1_averages_per_image_then_over_images():
    pred = torch.zeros(3, 9, 3)
    true = torch.zeros(3, 9, 3)
    true[0, :, 0] = 0.3  # image 0, one point: |0.3| per keypoint
    true[1, :, :] = 0.1  # image 1, two points: 0.3 and 0
    loss = offset_l1(pred, true, torch.tensor([0, 1, 1]), images=3)  # image 2 has no point
    assert loss.item() == pytest.approx((0.3 + 0.15) / 2)


def test_ground_truth_offsets_through_voting_and_fitting_recover_the_pose():
    batch = box_batch(torch.Generator().manual_seed(5), tasks=2, k=1, t=4, m=96)
    keypoints = batch.keypoints[:, None].expand(-1, 4, -1, -1)
    for weights in (batch.target_seg, 0.05 + 0.9 * batch.target_seg):  # selected points; the fallback
        # background points vote with garbage offsets; in the fallback they are down-weighted
        offsets = torch.where(batch.target_seg[..., None, None] > 0, batch.target_offsets,
                              torch.randn(batch.target_offsets.shape))
        pose = pose_from_offsets(batch.target_points, offsets, weights, keypoints)
        rotation, translation = pose[..., :9].unflatten(-1, (3, 3)), pose[..., 9:]
        corners = keypoints[..., :8, :]
        moved = corners @ rotation.transpose(-1, -2) + translation[..., None, :]
        true = corners @ batch.target_R.transpose(-1, -2) + batch.target_t[..., None, :]
        add = (moved - true).norm(dim=-1).mean(-1)
        assert add.max() < 1e-4 * keypoint_diameter(batch.keypoints).min()
