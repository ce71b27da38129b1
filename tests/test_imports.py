"""The one-way dependencies of DESIGN.md, for every package, read two ways: from the source (import
statements, and the ``"module:attr"`` references that registries resolve on first use) and in a fresh
interpreter (what importing every module of a package loads). Whole packages are globbed, so a new
module or subpackage is covered without a line here.

    assets.procedural  <-  generators  <-  benchmarks  ->  baselines
                                               |
                                       result records (JSON)  ->  leaderboard
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.conftest import ROOT

PACKAGES = ("assets", "generators", "baselines", "benchmarks", "leaderboard")
# A baseline takes tensors and returns tensors: no file formats, no command line. The standard
# library's are checked in the source only, as torch itself loads them.
FORMAT_AND_CLI_LIBRARIES = ("pyarrow", "pandas", "OpenEXR", "Imath", "cv2", "PIL", "imageio", "h5py",
                            "trimesh", "datasets", "rich")
FORMAT_AND_CLI_STDLIB = ("json", "csv", "pickle", "argparse")
FORBIDDEN = {  # package -> what it must not import; none imports the test suite, which is not installed
    "assets": ("generators", "benchmarks", "baselines", "leaderboard"),
    "generators": ("benchmarks", "baselines", "leaderboard"),
    "baselines": ("assets", "generators", "benchmarks", "leaderboard", *FORMAT_AND_CLI_LIBRARIES),
    "benchmarks": (),
    "leaderboard": (),  # and anything outside the standard library: it reads records only
}
STDLIB_ONLY = ("leaderboard",)
SOURCE_ONLY = {"baselines": FORMAT_AND_CLI_STDLIB}
# Libraries a package may use whose own imports are theirs, not the package's: Open3D (SA6D's
# registration) loads PIL for its image type at import. The probe imports them before it looks.
PRELOADED = {"baselines": ("open3d",)}
_REFERENCE = re.compile(r"([A-Za-z_]\w*)(?:\.\w+)*:\w+")  # a registry's lazy "module:attr"


def breaks_rule(package: str, top: str, in_source: bool) -> bool:
    """Whether ``package`` importing the top-level module ``top`` breaks the dependency rules."""
    if top in (package, "__future__"):
        return False
    if package in STDLIB_ONLY:
        return top not in sys.stdlib_module_names
    return top == "tests" or top in FORBIDDEN[package] or (in_source and top in SOURCE_ONLY.get(package, ()))


def source_imports(path: Path) -> Iterator[tuple[int, str]]:
    """(line, module) for every absolute import in a file and every ``"module:attr"`` string naming
    an mvsuite package (relative imports stay inside the package)."""
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            yield from ((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            yield node.lineno, node.module
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            match = _REFERENCE.fullmatch(node.value)
            if match and match[1] in (*PACKAGES, "tests"):
                yield node.lineno, node.value.split(":")[0]


def module_names(package: str) -> list[str]:
    names = []
    for path in sorted((ROOT / package).rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


@pytest.mark.parametrize("package", PACKAGES)
def test_source_imports_follow_the_dependency_rules(package):
    broken = [f"{path.relative_to(ROOT)}:{line} imports {name}"
              for path in sorted((ROOT / package).rglob("*.py"))
              for line, name in source_imports(path)
              if breaks_rule(package, name.split(".")[0], in_source=True)]
    assert broken == []


def _loaded_by(code: str) -> list:
    """Run ``code`` in a fresh interpreter at the repository root; it prints one JSON value last."""
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.slow
@pytest.mark.parametrize("package", [p for p in PACKAGES if FORBIDDEN[p] or p in STDLIB_ONLY])
def test_importing_every_module_of_a_package_loads_nothing_it_must_not(package):
    probe = ("import importlib, json, sys\n"
             + "".join(f"import {name}\n" for name in PRELOADED.get(package, ()))
             + "before = set(sys.modules)\n"
             + f"for name in {module_names(package)!r}:\n"
             + "    importlib.import_module(name)\n"
             + "print(json.dumps(sorted({m.split('.')[0] for m in set(sys.modules) - before})))")
    loaded = _loaded_by(probe)
    assert package in loaded
    assert [top for top in loaded if breaks_rule(package, top, in_source=False)] == []


@pytest.mark.slow
@pytest.mark.parametrize("cli", ["generators.cli", "benchmarks.cli"])
def test_listing_imports_no_torch_or_bpy(cli):
    # the registries hold "module:attr" strings until an entry is used
    probe = (f"import contextlib, io, json, sys; from {cli} import main\n"
             "with contextlib.redirect_stdout(io.StringIO()):\n"
             "    code = main(['list'])\n"
             "print(json.dumps([code, sorted({m.split('.')[0] for m in sys.modules})]))")
    code, loaded = _loaded_by(probe)
    assert code == 0
    assert {"torch", "bpy"} & set(loaded) == set()
