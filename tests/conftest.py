"""Shared fixtures: the test-only `toy` recipe, registered for the session, and one tiny dataset."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

import generators  # noqa: F401  (before anything loads NumPy: it sets NumPy's CPU settings)

ROOT = Path(__file__).resolve().parents[1]

# Property-based tests draw the same examples on every run (a CI gate must not flake on an example
# no one saw); `pytest --hypothesis-profile=explore` draws new ones.
from hypothesis import settings as _hypothesis  # noqa: E402

_hypothesis.register_profile("ci", derandomize=True, database=None)
_hypothesis.register_profile("explore", derandomize=False, max_examples=200)
_hypothesis.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
TOY_REF = "tests.generators.toy_recipe:Toy"


@pytest.fixture(autouse=True)
def _isolated_home(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path_factory.getbasetemp() / "mvsuite-home"))


# The toy recipe's tiny preset at seed 0: a change here is a change of the format or the recipe.
TOY_TINY_FINGERPRINT = "ae99285b685b8deaacaaf4059752e480289703d68b1e1b2d4753152e52db198f"


def _register_test_entries() -> None:
    """The toy recipe, a toy benchmark dataset and a trainable test method. At import time, so
    that tests parametrised over the registries see them when they are collected."""
    from benchmarks.registry import DATASETS, METHODS, BenchmarkDataset, MethodEntry
    from generators.datasets import RECIPES

    RECIPES.register("toy", TOY_REF)
    DATASETS.register("toy", BenchmarkDataset(
        name="toy", recipe="toy", inputs=("image",), label="centre", label_kind="vector",
        metrics=("pixel_err",), headline="pixel_err", fingerprints={"tiny": TOY_TINY_FINGERPRINT},
        context_range=(1, 2), eval_context=2, targets=1, tasks_per_batch=4, eval_draws=2))
    METHODS.register("linear-test", MethodEntry(
        "linear-test", "tests.benchmarks.linear_method:LinearMethod", datasets=("toy",),
        smoke={"lr": 1e-2}, steps=6))


_register_test_entries()


@pytest.fixture(scope="session")
def toy_dataset(tmp_path_factory) -> Path:
    """A tiny toy dataset made once per session; tests must not modify it."""
    from generators.framework import make_dataset
    from tests.generators.toy_recipe import Toy, ToyConfig

    out = tmp_path_factory.mktemp("toy") / "toy-tiny"
    make_dataset(Toy(), ToyConfig.preset("tiny"), str(out), preset="tiny", workers=1)
    return out


def run_cli(*args: str, cwd: Path = ROOT, env: dict | None = None, **kwargs):
    """Run ``python -m generators.cli ARGS`` in a subprocess."""
    import subprocess

    full_env = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", "generators.cli", *args], cwd=cwd, env=full_env,
                          capture_output=True, text=True, **kwargs)
