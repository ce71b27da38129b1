"""The one declaration of each metric's direction and range, and who reads it."""

import math

import pytest

from benchmarks.metrics import HIGHER_IS_BETTER
from benchmarks.metrics import METRICS as FUNCTIONS
from leaderboard.metrics import METRICS, TOLERANCE, Metric
from tests.leaderboard.test_published_results import _published


def test_benchmarks_and_the_leaderboard_list_the_same_metrics_with_the_same_directions():
    assert set(FUNCTIONS.names()) == set(METRICS)
    assert HIGHER_IS_BETTER == {name: m.higher_is_better for name, m in METRICS.items()}


def test_every_published_metric_is_declared_with_the_direction_its_records_claim():
    claimed = {(name, info["higher_is_better"]) for _, record in _published()
               for name, info in record.metric_info.items()}
    assert {name for name, _ in claimed} <= set(METRICS)
    assert {(name, METRICS[name].higher_is_better) for name, _ in claimed} == claimed


@pytest.mark.parametrize("name, inside, outside", [
    ("pixel_err", [0.0, 35.5, 1e9], [-1e-6, -3.0]),
    ("add", [0.0, 0.41], [-0.01]),  # metres
    ("add_s_acc_0.1", [0.0, 0.375, 1.0, 1.0 + TOLERANCE / 2], [1.5, -0.1]),
    ("5deg5cm", [0.0, 1.0], [1.01]),
    ("rot_err_deg", [0.0, 180.0], [180.5, -1.0]),
    ("angular_err_deg", [92.9], [181.0]),
    ("cos_sin_loss", [0.0, 4.0], [4.1]),
    ("quat_loss", [math.sqrt(2)], [1.5]),
    ("cluster_ari", [-0.0065, 0.33, 1.0], [-1.5, 1.2]),  # adjusted: slightly below 0 by chance
    ("ari", [-1.0, 1.0], [1.1]),
    ("silhouette", [-1.0, 0.02, 1.0], [-1.01]),
    ("calinski_harabasz", [0.0, 2169.8], [-1.0]),
    ("davies_bouldin", [0.0, 2.04], [-0.1]),
    ("mutual_info", [0.0, 3.29], [-0.5]),
    ("psnr", [0.0, 48.0], [-1.0]),
    ("ssim", [-1.0, 1.0], [1.5]),
    ("grasp_error_rate", [0.5], [2.0]),
])
def test_declared_ranges(name, inside, outside):
    metric = METRICS[name]
    assert all(metric.contains(v) for v in inside), inside
    assert not any(metric.contains(v) for v in outside), outside


def test_range_texts_and_empty_ranges():
    assert METRICS["pixel_err"].range_text == ">= 0"
    assert METRICS["grasp_accuracy"].range_text == "in [0, 1]"
    assert METRICS["silhouette"].range_text == "in [-1, 1]"
    assert METRICS["quat_loss"].range_text == "in [0, 1.41421]"
    with pytest.raises(ValueError, match="empty range"):
        Metric("broken", True, 1, 0, "score")


def test_every_declaration_names_a_known_unit():
    assert {m.unit for m in METRICS.values()} <= {"metres", "pixels", "degrees", "decibels", "nats",
                                                 "seconds", "fraction", "score"}
    assert all(m.low == 0 and m.high == 1 for m in METRICS.values() if m.unit == "fraction")
