"""The per-object logit shift of `scripts/grasp_context_value.py`: maximum likelihood under a prior."""

import numpy as np

from scripts.grasp_context_value import shift


def test_with_a_flat_prior_the_shift_is_the_log_odds_of_the_outcomes():
    outcomes = np.array([1, 1, 1, 0], float)
    assert np.isclose(shift(np.zeros(4), outcomes, prior=1e6), np.log(3), atol=1e-6)


def test_the_shift_moves_logits_towards_the_outcomes_and_the_prior_pulls_it_to_zero():
    logits = np.array([2.0, 1.0, 0.5, -0.5])  # the model is too sure these succeed
    outcomes = np.zeros(4)
    loose, tight = shift(logits, outcomes, prior=10.0), shift(logits, outcomes, prior=0.1)
    assert loose < tight < 0
    assert abs(tight) < 0.05
    assert shift(np.zeros(0), np.zeros(0)) == 0.0  # no context: no shift
