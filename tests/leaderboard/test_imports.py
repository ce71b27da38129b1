"""The leaderboard reads records only: standard library, no torch, no generators/benchmarks/baselines."""

import ast
import subprocess
import sys

from tests.conftest import ROOT

FORBIDDEN = ("torch", "generators", "benchmarks", "baselines")


def test_importing_the_leaderboard_loads_no_torch_or_other_mvsuite_package():
    probe = ("import sys; import leaderboard.tables, leaderboard.page, leaderboard.validate; "
             f"bad = sorted(m for m in sys.modules if m.split('.')[0] in {FORBIDDEN!r}); print(bad)")
    out = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, check=True, capture_output=True, text=True)
    assert out.stdout.strip() == "[]"


def test_leaderboard_source_imports_only_the_standard_library_and_itself():
    for path in sorted((ROOT / "leaderboard").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                ok = top in sys.stdlib_module_names or top in ("leaderboard", "__future__")
                assert ok, (path.name, name)
