"""Fixed splits by category and object, shared by every recipe.

Every object appears in exactly one split: of each training category, the last ``held_out``
fraction of its objects is held out (first half ``val_ic``, second half ``test_ic``); every object
of an unseen category is in ``test_cc``. No randomness: objects are random instances already.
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
    objects_per_category: int,
    held_out: float,
    test_cc_objects: int | None = None,
) -> dict[str, list[Obj]]:
    if not 0 <= held_out < 1:
        raise ValueError(f"held_out must be in [0, 1), got {held_out}")
    n_held = math.ceil(held_out * objects_per_category) if held_out > 0 else 0
    n_val = n_held // 2
    first_held = objects_per_category - n_held
    splits: dict[str, list[Obj]] = {"train": [], "val_ic": [], "test_ic": [], "test_cc": []}
    for cat in train_categories:
        splits["train"] += [(cat, i) for i in range(first_held)]
        splits["val_ic"] += [(cat, i) for i in range(first_held, first_held + n_val)]
        splits["test_ic"] += [(cat, i) for i in range(first_held + n_val, objects_per_category)]
    n_cc = objects_per_category if test_cc_objects is None else test_cc_objects
    for cat in test_categories:
        splits["test_cc"] += [(cat, i) for i in range(n_cc)]
    return {name: objs for name, objs in splits.items() if objs}


def chunks(items: Sequence[T], size: int) -> list[tuple[T, ...]]:
    """Consecutive groups of at most ``size`` items (the last may be shorter)."""
    if size < 1:
        raise ValueError(f"chunk size must be positive, got {size}")
    return [tuple(items[i:i + size]) for i in range(0, len(items), size)]
