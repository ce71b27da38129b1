from benchmarks.perf import CASES, Figure


def test_metrics_perf_case_runs_and_reports_the_ratio():
    figures = CASES.get("metrics")(quick=True)  # checks batched ADD against the loop itself
    assert all(isinstance(f, Figure) for f in figures)
    names = [f.name for f in figures]
    assert any("speed-up" in n for n in names) and any("loop" in n for n in names)
    assert all(f.value > 0 for f in figures)
