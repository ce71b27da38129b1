"""Declared hyperparameters: types from the defaults, ranges and choices from the rules."""

import math

import pytest

from baselines.cnp import CNP
from baselines.gaml.method import GAML
from baselines.hyperparameters import AT_LEAST_ONE, POSITIVE, Rule, check, check_value
from baselines.maml import MAML


@pytest.mark.parametrize("value, default, rule, message", [
    ("abc", 1e-3, POSITIVE, "takes a number"),
    (True, 1e-3, POSITIVE, "takes a number"),
    (math.nan, 1e-3, POSITIVE, "finite"),
    (0.0, 1e-3, POSITIVE, "must be > 0"),
    (1.5, 8, AT_LEAST_ONE, "takes an integer"),
    (0, 8, AT_LEAST_ONE, "must be >= 1"),
    (1, False, None, "true or false"),
    ("sum", "max", Rule(choices=("mean", "max")), "one of 'mean', 'max'"),
    (3, "max", Rule(choices=("mean", "max")), "takes a string"),
    (1.5, None, Rule(0, kind=int), "takes an integer"),
    (-1, None, Rule(0, kind=int), "must be >= 0"),
    (2.0, 1.0, Rule(0, 1), "<= 1"),
])
def test_bad_values_are_refused_naming_what_the_hyperparameter_takes(value, default, rule, message):
    with pytest.raises(ValueError, match=message):
        check_value("h", value, default, rule)


@pytest.mark.parametrize("value, default, rule", [
    (2, 1e-3, POSITIVE),  # an integer is a number
    (8, 8, AT_LEAST_ONE), (True, False, None), ("mean", "max", Rule(choices=("mean", "max"))),
    (None, None, Rule(0, kind=int)), (3, None, Rule(0, kind=int)),
    ("image", 1.0, Rule(0, above=True, choices=("image",))),  # an extra value of a number
])
def test_good_values_pass(value, default, rule):
    check_value("h", value, default, rule)


def test_every_rule_names_a_hyperparameter_and_the_defaults_pass_their_rules():
    for method in (CNP, MAML, GAML):
        assert set(method.rules) <= set(method.defaults)
        check(method.name, method.defaults, method.rules, method.defaults)
    with pytest.raises(ValueError, match="has no hyperparameter 'nope'"):
        check("cnp", CNP.defaults, CNP.rules, {"nope": 1})
