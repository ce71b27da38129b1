"""Fixed splits by category and object, shared by every recipe that has objects.

Every object appears in exactly one split: of each training category, the first objects are
``train``, the next ``val_ic`` and the next ``test_ic`` (unseen objects of seen categories); the
objects of an unseen category are ``test_cc``. No randomness: objects are random instances already.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TypeVar

T = TypeVar("T")
Obj = tuple[str, int]


def object_splits(
    train_categories: Sequence[str],
    test_categories: Sequence[str],
    counts: tuple[int, int, int],
    test_cc_objects: int,
) -> dict[str, list[Obj]]:
    """The splits of (category, instance) pairs; ``counts`` is (train, val_ic, test_ic) objects per
    training category. Empty splits are left out."""
    train, val, test = counts
    first_test = train + val
    bounds = {"train": (0, train), "val_ic": (train, first_test), "test_ic": (first_test, first_test + test)}
    splits = {name: [(c, i) for c in train_categories for i in range(lo, hi)]
              for name, (lo, hi) in bounds.items()}
    splits["test_cc"] = [(c, i) for c in test_categories for i in range(test_cc_objects)]
    return {name: objs for name, objs in splits.items() if objs}


def held_out_counts(objects_per_category: int, held_out: int) -> tuple[int, int, int]:
    """(train, val_ic, test_ic) objects per category when ``held_out`` of them are held out:
    val_ic the smaller half, test_ic the larger."""
    if not 0 <= held_out <= objects_per_category:
        raise ValueError(f"cannot hold out {held_out} of {objects_per_category} objects")
    return objects_per_category - held_out, held_out // 2, held_out - held_out // 2


def fraction_splits(
    train_categories: Sequence[str], test_categories: Sequence[str], objects_per_category: int,
    held_out: float,
) -> dict[str, list[Obj]]:
    """`object_splits` holding out a fraction of each training category's objects (rounded up),
    with all ``objects_per_category`` objects of each unseen category in test_cc."""
    if not 0 <= held_out < 1:
        raise ValueError(f"held_out must be in [0, 1), got {held_out}")
    n = objects_per_category
    return object_splits(train_categories, test_categories, held_out_counts(n, math.ceil(held_out * n)), n)


def chunks(items: Sequence[T], size: int) -> list[tuple[T, ...]]:
    """Consecutive groups of at most ``size`` items (the last may be shorter)."""
    if size < 1:
        raise ValueError(f"chunk size must be positive, got {size}")
    return [tuple(items[i:i + size]) for i in range(0, len(items), size)]
