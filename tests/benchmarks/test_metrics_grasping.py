import numpy as np
import pytest

from benchmarks.metrics.grasping import grasp_accuracy, grasp_error_rate


def test_grasp_error_rate_counts_false_positives_and_negatives():
    scores = [0.9, 0.2, 0.6, 0.4, 0.5]
    outcomes = [1, 0, 0, 1, 1]
    # predictions at > 0.5: 1 0 1 0 0 -> one false positive, two false negatives
    assert grasp_error_rate(scores, outcomes) == pytest.approx(3 / 5)
    assert grasp_error_rate(scores, outcomes, threshold=0.3) == pytest.approx(1 / 5)
    assert grasp_error_rate([0.7, 0.1], [True, False]) == 0.0


def test_grasp_error_rate_rejects_bad_input():
    with pytest.raises(ValueError):
        grasp_error_rate([0.2, 0.8], [0, 2])
    with pytest.raises(ValueError):
        grasp_error_rate([0.2, 0.8, 0.1], [0, 1])


def test_grasp_accuracy_is_the_success_fraction_of_trials():
    assert grasp_accuracy([1, 0, 1, 1]) == pytest.approx(0.75)
    assert grasp_accuracy(np.zeros(5, bool)) == 0.0
    with pytest.raises(ValueError):
        grasp_accuracy([])
