"""Pose episodes (`benchmarks.pose.episodes`): labels are geometry (points on the depth, offsets to
the posed keypoints, segmentation from the mask), batches are a function of (seed, step), and the
decode cache changes nothing."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from benchmarks.pose.episodes import PoseIndex, PoseTrainEpisodes
from generators.dataset import open_dataset
from generators.datasets import mcms


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    from generators.framework import make_dataset

    config = mcms.MCMSConfig.preset("tiny", occlusion=0.2, train_objects=2, val_objects=0, test_objects=0,
                                    test_cc_objects=0, images_per_object=3)
    out = tmp_path_factory.mktemp("pose-episodes") / "ds"
    make_dataset(mcms.MCMS(), config, str(out), preset="tiny", workers=1)
    return open_dataset(out)


def test_points_offsets_and_labels_are_the_images_geometry(dataset):
    index = PoseIndex(dataset, "train", points=64)
    for row in range(3):
        sample = index.sample(row, np.random.default_rng(row))
        stored = dataset.get("train", row)
        K, depth = stored["K"], stored["depth"]
        w = depth.shape[1]
        v, u = np.divmod(sample.pixels, w)  # stored size: the pixel grid is the image's
        np.testing.assert_allclose(sample.points[:, 2], depth[v, u], rtol=1e-6)
        np.testing.assert_allclose(sample.points[:, 0], (u - K[0, 2]) * depth[v, u] / K[0, 0],
                                   rtol=1e-5, atol=1e-6)
        keypoints = stored["keypoints_3d"][0] @ stored["R"][0].T + stored["t"][0]
        np.testing.assert_allclose(sample.offsets + sample.points[:, None],
                                   np.broadcast_to(keypoints, sample.offsets.shape), atol=1e-5)
        assert np.array_equal(sample.seg == 1, stored["mask"][v, u] == 1)


def test_batches_are_a_function_of_seed_and_step_and_the_cache_changes_nothing(dataset):
    def batches(cache_bytes: int):
        index = PoseIndex(dataset, "train", points=32, size=(64, 48), cache_bytes=cache_bytes)
        episodes = PoseTrainEpisodes(index, seed=3, steps=4, tasks_per_batch=2, context_range=(1, 2),
                                     images_per_task=3)
        return [episodes[i] for i in (0, 1, 2, 1)], index

    cached, index = batches(2**30)
    uncached, bare = batches(0)
    assert index._cached_bytes > 0 and bare._cached_bytes == 0
    for a, b in zip(cached, uncached, strict=True):
        for name in a.__dataclass_fields__:
            assert torch.equal(getattr(a, name), getattr(b, name)), name
    for name in cached[1].__dataclass_fields__:  # step 1 drawn twice: the same batch
        assert torch.equal(getattr(cached[1], name), getattr(cached[3], name)), name
