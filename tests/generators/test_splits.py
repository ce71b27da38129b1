"""The one split function: every object in exactly one split, the counts each recipe asks for."""

from __future__ import annotations

import math

import pytest

from generators.splits import chunks, fraction_splits, held_out_counts, object_splits


def test_counts_give_consecutive_objects_per_category():
    splits = object_splits(("a", "b"), ("z",), (2, 1, 2), 3)
    assert splits == {
        "train": [("a", 0), ("a", 1), ("b", 0), ("b", 1)],
        "val_ic": [("a", 2), ("b", 2)],
        "test_ic": [("a", 3), ("a", 4), ("b", 3), ("b", 4)],
        "test_cc": [("z", 0), ("z", 1), ("z", 2)],
    }
    assert list(object_splits(("a",), (), (3, 0, 0), 0)) == ["train"]  # empty splits left out


@pytest.mark.parametrize(("n", "fraction"), [(20, 0.05), (100, 0.2), (4, 0.5), (6, 0.0), (7, 0.3)])
def test_a_fraction_holds_out_its_rounded_up_count_halved(n, fraction):
    splits = fraction_splits(("a", "b"), ("z",), n, fraction)
    held = math.ceil(fraction * n)
    assert held_out_counts(n, held) == (n - held, held // 2, held - held // 2)
    assert sum(len(v) for v in splits.values()) == 3 * n
    assert len({o for v in splits.values() for o in v}) == 3 * n
    assert len(splits.get("val_ic", [])) == 2 * (held // 2) and len(splits["test_cc"]) == n


def test_bad_arguments():
    with pytest.raises(ValueError):
        fraction_splits(("a",), (), 4, 1.0)
    with pytest.raises(ValueError):
        held_out_counts(4, 5)
    with pytest.raises(ValueError):
        chunks([1, 2], 0)
    assert chunks([1, 2, 3], 2) == [(1, 2), (3,)]
