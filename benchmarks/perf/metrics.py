"""Speed of the pose metrics: batched ADD (and ADD-S) over many poses against a per-pose loop."""

from __future__ import annotations

import time

import numpy as np

from benchmarks.perf import Figure


def _random_rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    from benchmarks.metrics.angles import quat_to_matrix

    return quat_to_matrix(rng.normal(size=(n, 4)))  # normalised Gaussians are uniform on SO(3)


def _add_loop(R_est, t_est, R_gt, t_gt, pts) -> np.ndarray:
    """The bop_toolkit way, one pose at a time: transform both point sets, mean distance."""
    return np.array([np.linalg.norm((pts @ Re.T + te) - (pts @ Rg.T + tg), axis=1).mean()
                     for Re, te, Rg, tg in zip(R_est, t_est, R_gt, t_gt, strict=True)])


def _best_of(repeats: int, fn, *args) -> tuple[float, np.ndarray]:
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn(*args)
        times.append(time.perf_counter() - start)
    return min(times), result


def run(quick: bool = False) -> list[Figure]:
    from benchmarks.metrics.pose import add, add_s

    n, m = (1_000, 500) if quick else (10_000, 500)
    rng = np.random.default_rng(0)
    pts = rng.uniform(-0.05, 0.05, (m, 3))  # a 10 cm object
    R_gt, R_est = _random_rotations(rng, n), _random_rotations(rng, n)
    t_gt = rng.uniform([-0.2, -0.2, 0.5], [0.2, 0.2, 1.5], (n, 3))
    t_est = t_gt + rng.normal(0, 0.01, (n, 3))
    repeats = 3
    batched_s, batched = _best_of(repeats, add, R_est, t_est, R_gt, t_gt, pts)
    loop_s, looped = _best_of(repeats, _add_loop, R_est, t_est, R_gt, t_gt, pts)
    if not np.allclose(batched, looped, rtol=1e-9, atol=1e-12):
        raise AssertionError("batched ADD disagrees with the per-pose loop")
    adds_s, _ = _best_of(1, add_s, R_est, t_est, R_gt, t_gt, pts)
    case = f"metrics ({n} poses, {m} model points, best of {repeats})"
    return [
        Figure(case, "ADD, batched", batched_s * 1e3, "ms"),
        Figure(case, "ADD, per-pose loop", loop_s * 1e3, "ms"),
        Figure(case, "ADD speed-up (loop / batched)", loop_s / batched_s, "x", "report the ratio"),
        Figure(case, "ADD-S, batched (one KD-tree, all cores)", adds_s * 1e3, "ms"),
    ]
