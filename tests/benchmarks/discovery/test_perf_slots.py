import torch

from benchmarks.perf import CASES, Figure
from benchmarks.perf.slots import peak_bytes


def test_peak_bytes_counts_what_is_alive_at_once():
    mib = 2**20

    def two_at_once():
        a = torch.ones(mib // 4)  # 1 MiB of float32
        b = torch.ones(mib // 2)  # 2 MiB, while a lives
        return float(a.sum() + b.sum())

    def one_after_another():
        for _ in range(3):
            float(torch.ones(mib // 4).sum())  # each 1 MiB freed before the next

    assert 3 * mib <= peak_bytes(two_at_once) < 4 * mib
    assert mib <= peak_bytes(one_after_another) < 2 * mib
    kept = torch.ones(mib)
    assert peak_bytes(lambda: kept.add_(1)) < mib // 4  # in place: nothing new


def test_slots_perf_case_reports_speed_and_peak_memory():
    figures = CASES.get("slots")(quick=True)
    assert all(isinstance(f, Figure) for f in figures)
    peaks = {f.name: f.value for f in figures if f.unit == "MiB/image"}
    assert any("training" in n for n in peaks) and any("mean-shift" in n for n in peaks)
    assert all(f.value > 0 for f in figures)
    # an image 4x the pixels needs more memory for the same init
    assert peaks["mean-shift 20 seeds, 32x32 px: peak"] > peaks["mean-shift 20 seeds, 16x16 px: peak"]


def test_mean_shift_keeps_at_most_two_seeds_by_pixels_matrices_alive():
    from baselines.slots.clustering import kmeans, mean_shift

    x = torch.randn(2, 64 * 64, 32, generator=torch.Generator().manual_seed(0))
    kernel = 2 * 20 * 64 * 64 * 4  # one float32 (B, seeds, N) matrix
    # was 2.6 of them: a (B, N, D) temporary of the squared norms beside the kernel matrices
    assert peak_bytes(lambda: mean_shift(x, 20, 0.15, 1.0)) <= 2.1 * kernel
    assert peak_bytes(lambda: kmeans(x, 10)) <= 2.1 * kernel / 2 + 2 * 64 * 64 * 8  # + the assignments
