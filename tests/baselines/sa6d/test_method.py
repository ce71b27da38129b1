"""SA6D and the Gen6D-like baseline on a synthetic episode: shapes, the latency stages, and what
each may read (SA6D never the true diameter)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from baselines.api import TaskSpec
from baselines.sa6d.batches import STAGES, FewShotEpisode, SegmentationBatch
from baselines.sa6d.method import ABLATIONS, SA6D, Gen6DLike

H, W = 24, 32
K = np.array([[30.0, 0, 16], [0, 30.0, 12], [0, 0, 1]])


def _episode(m: int = 3, q: int = 2, diameter: float = 0.2) -> FewShotEpisode:
    """A box in front of a wall: depth 0.6 m where the box is, 1.0 m elsewhere; colours random."""
    rng = np.random.default_rng(0)
    n = m + q
    depth = np.full((n, H, W), 1.0, np.float32)
    depth[:, 8:16, 10:22] = 0.6
    rgb = rng.integers(0, 255, (n, H, W, 3), dtype=np.uint8)
    rgb[:, 8:16, 10:22] = [200, 30, 30]
    R = np.stack([np.eye(3)] * n)
    t = np.tile([0.0, 0.0, 0.65], (n, 1))
    Ks = np.stack([K] * n)
    return FewShotEpisode(rgb[:m], depth[:m], Ks[:m], R[:m], t[:m], rgb[m:], depth[m:], Ks[m:], diameter)


@pytest.mark.parametrize("ablation", ABLATIONS)
def test_sa6d_predicts_every_query_without_the_true_diameter(ablation, one_thread):
    spec = TaskSpec((3, H, W), 12)
    hparams = {"width": 4, "dim": 4, "max_iterations": 2, "ablation": ablation}
    torch.manual_seed(0)
    method = SA6D(spec, hparams, seed=0)
    batch = SegmentationBatch(torch.rand(2, 3, H, W), torch.rand(2, 3, H, W) + 0.5,
                              torch.randint(0, 3, (2, H, W)), torch.ones(2, H, W, dtype=torch.bool))
    assert np.isfinite(method.train_step(batch)["loss"])
    episode = _episode()
    first = method.predict(episode)
    blind = method.predict(dataclasses.replace(episode, diameter=float("nan")))
    assert first.R.shape == (2, 3, 3) and first.t.shape == (2, 3) and first.segments.shape == (2, H, W)
    assert np.allclose(first.R, blind.R) and np.allclose(first.t, blind.t)  # the diameter is not read
    assert np.allclose(np.einsum("nij,nkj->nik", first.R, first.R), np.eye(3), atol=1e-6)
    assert set(first.seconds) == set(STAGES) and all(v.shape == (2,) for v in first.seconds.values())


def test_gen6d_like_reads_the_diameter_only_when_told_to():
    spec = TaskSpec((3, H, W), 12)
    episode = _episode()
    given = Gen6DLike(spec, {"diameter": 0.0}).predict(episode)
    other = Gen6DLike(spec, {"diameter": 0.0}).predict(dataclasses.replace(episode, diameter=0.4))
    fixed = [Gen6DLike(spec, {"diameter": 0.1}).predict(dataclasses.replace(episode, diameter=d))
             for d in (0.2, 0.4)]
    assert not np.allclose(given.t, other.t)  # t_z = d f / s
    assert np.allclose(fixed[0].t, fixed[1].t) and fixed[0].segments is None
    assert np.all(given.seconds["segmentation"] == 0) and np.all(given.seconds["adaptation"] == 0)
