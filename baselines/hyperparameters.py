"""Declared hyperparameters: each method's ``defaults`` give every name and its type, and its
``rules`` (`Rule`) the values it takes; `check` validates a set of values before anything is built,
so a bad ``--hparam`` is one clear message rather than a failure deep inside a network.

The type of a value is that of its default: a bool takes a bool, an int an int, a float any finite
number, a string a string (one of ``choices`` where declared). A default of None takes None or the
rule's ``kind``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Rule:
    """The values one hyperparameter takes beyond its default's type."""

    low: float | None = None  # inclusive, or exclusive with ``above``
    high: float | None = None  # inclusive
    above: bool = False  # ``low`` itself is not allowed (a learning rate > 0)
    choices: tuple[Any, ...] = ()  # the allowed values of a string (or the extra values of a number)
    kind: type | None = None  # the type where the default is None
    note: str = ""  # why some values are not among the choices, said when one is given

    def describe(self) -> str:
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.above else '>='} {self.low:g}")
        if self.high is not None:
            parts.append(f"<= {self.high:g}")
        return " and ".join(parts)


POSITIVE = Rule(0, above=True)
NON_NEGATIVE = Rule(0)
AT_LEAST_ONE = Rule(1)


def _type_name(value: Any) -> str:
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string"}.get(
        type(value), type(value).__name__)


def check_value(name: str, value: Any, default: Any, rule: Rule | None) -> None:
    """A `ValueError` naming ``name`` and what it takes, unless ``value`` fits."""
    rule = rule or Rule()
    if value in rule.choices and not isinstance(value, bool):
        return
    expected = rule.kind if default is None else type(default)
    if default is None and value is None:
        return
    if expected is None:
        raise ValueError(f"hyperparameter {name} takes no value but its default None")
    ok = (isinstance(value, bool) if expected is bool
          else isinstance(value, int) and not isinstance(value, bool) if expected is int
          else isinstance(value, int | float) and not isinstance(value, bool) if expected is float
          else isinstance(value, expected))
    if not ok:
        extra = f" or one of {', '.join(map(repr, rule.choices))}" if rule.choices else ""
        raise ValueError(f"hyperparameter {name} takes {_type_name(expected())}{extra}, got {value!r}")
    if isinstance(value, str):
        if rule.choices and value not in rule.choices:
            why = f" ({rule.note})" if rule.note else ""
            raise ValueError(f"hyperparameter {name} takes one of {', '.join(map(repr, rule.choices))}, "
                             f"got {value!r}{why}")
        return
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"hyperparameter {name} takes a finite number, got {value!r}")
    if isinstance(value, bool):
        return
    too_low = rule.low is not None and (value <= rule.low if rule.above else value < rule.low)
    if too_low or (rule.high is not None and value > rule.high):
        raise ValueError(f"hyperparameter {name} must be {rule.describe()}, got {value!r}")


def check(method_name: str, defaults: Mapping[str, Any], rules: Mapping[str, Rule],
          values: Mapping[str, Any]) -> None:
    """Every value of ``values`` checked against its declaration; an unknown name is an error."""
    unknown = sorted(set(values) - set(defaults))
    if unknown:
        raise ValueError(f"{method_name} has no hyperparameter {unknown[0]!r} "
                         f"(it has: {', '.join(sorted(defaults))})")
    for name, value in values.items():
        check_value(name, value, defaults[name], rules.get(name))
