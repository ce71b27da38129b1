"""How a run is named in the leaderboard: its method, the choices that define the variant and its
augmentations, e.g. ``cnp (max, FCL) + DA`` or ``maml (head) + MR``; a precision other than fp32
is one more word (``cnp (CA, bf16)``).

The words come from the method (`baselines.api.Method.describe`); any other hyperparameter given
on the command line that differs from the default is added as ``key=value``, so two different
configurations never share a name (and so a table row).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import Any


def run_label(method: str, describe, hparams: dict[str, Any], defaults: dict[str, Any],
              overrides: dict[str, Any], flags: Iterable[str], precision: str = "fp32") -> str:
    """``method (words, key=value..., precision) + FLAG...``; ``describe`` is the method class's
    `describe`."""
    words, covered = describe(hparams)
    extra = [f"{k}={_text(v)}" for k, v in sorted(overrides.items())
             if k not in covered and (k not in defaults or defaults[k] != v)]
    parts = [*words, *extra, *([precision] if precision != "fp32" else [])]
    name = f"{method} ({', '.join(parts)})" if parts else method
    return name + "".join(f" + {flag.upper()}" for flag in flags)


def _text(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value)
