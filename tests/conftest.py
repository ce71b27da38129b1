"""Shared fixtures: the test-only `toy` recipe, registered for the session, and one tiny dataset."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TOY_REF = "tests.generators.toy_recipe:Toy"


@pytest.fixture(autouse=True)
def _isolated_home(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path_factory.getbasetemp() / "mvsuite-home"))


@pytest.fixture(scope="session", autouse=True)
def toy_registered():
    from generators.datasets import RECIPES

    RECIPES.register("toy", TOY_REF)
    yield
    RECIPES.unregister("toy")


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
