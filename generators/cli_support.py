"""What both command-line tools (mvgen, mvbench) share: the one-line usage-error parser, where
datasets live by default, and resolving a recipe given by name or as ``module:Class``."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from generators.errors import UsageError

HOME_ENV = "MVSUITE_HOME"


class UsageParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr and exit status 2 (via `UsageError`)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{message} (see: {self.prog} --help)")


def mvsuite_home() -> Path:
    return Path(os.environ.get(HOME_ENV) or Path.home() / ".cache" / "mvsuite")


def default_dataset_dir(dirname: str) -> str:
    """``$MVSUITE_HOME/datasets/<dirname>``: where mvgen writes and mvbench looks by default."""
    return str(mvsuite_home() / "datasets" / dirname)


def recipe_class(name: str):
    """A registered recipe name, or ``package.module:Class`` for a recipe outside mvsuite."""
    from generators.datasets import RECIPES
    from generators.recipe import Recipe
    from generators.registry import resolve

    cls = resolve(name) if ":" in name else RECIPES.get(name)
    if not (isinstance(cls, type) and issubclass(cls, Recipe) and hasattr(cls, "Config")):
        raise UsageError(f"{name!r} is not a recipe (a subclass of generators.recipe.Recipe with a Config)")
    return cls


def importable_working_dir() -> None:
    """Let ``module:Class`` references name modules in the working folder, as ``python -m`` does."""
    if os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())
