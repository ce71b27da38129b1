"""mvbench end to end: run -> records -> report; list; user errors exit 2."""

import json
import subprocess
import sys

from benchmarks.cli import main
from tests.conftest import ROOT


def test_run_then_report_builds_the_tables(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    runs, board = tmp_path / "runs", tmp_path / "board"
    assert (
        main(
            [
                "run",
                "--method",
                "context-mean",
                "--dataset",
                "toy",
                "--seeds",
                "0,1",
                "--out",
                str(runs),
                "--quiet",
            ]
        )
        == 0
    )
    assert sorted(p.name for p in (runs / "context-mean" / "toy-tiny").glob("*.json")) == [
        "seed-0.json",
        "seed-1.json",
    ]
    # a record with a wrong fingerprint is rejected with its reason, the others make the table
    bad = json.loads((runs / "context-mean" / "toy-tiny" / "seed-1.json").read_text())
    bad["fingerprint"], bad["seed"] = "0" * 64, 7
    (runs / "bad.json").write_text(json.dumps(bad))
    capsys.readouterr()
    assert main(["report", str(runs), "--out", str(board)]) == 0
    captured = capsys.readouterr()
    assert "bad.json" in captured.err and "fingerprint" in captured.err
    assert "2 records accepted, 1 rejected" in captured.out
    table = (board / "README.md").read_text()
    assert (
        "| context-mean | 2 |" in table
        and (board / "toy-tiny.csv").exists()
        and (board / "index.html").exists()
    )
    assert main(["report", str(runs / "bad.json"), "--out", str(tmp_path / "none")]) == 2
    assert not (tmp_path / "none").exists()


def test_list_imports_no_torch(capsys):
    assert main(["list"]) == 0
    assert "context-mean" in capsys.readouterr().out
    probe = (
        "import sys; from benchmarks.cli import main; main(['list']); "
        "assert 'torch' not in sys.modules and 'bpy' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", probe], cwd=ROOT, check=True, capture_output=True)


def test_usage_errors(tmp_path, capsys):
    assert main(["run", "--method", "nope", "--dataset", "toy"]) == 2
    assert main(["run", "--method", "context-mean", "--dataset", "nope"]) == 2
    assert main(["run", "--method", "context-mean", "--dataset", "toy", "--seeds", "a,b"]) == 2
    assert main(["report", str(tmp_path / "missing")]) == 2
    assert main(["perf", "--case", "nope"]) == 2
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("mvbench: error:")]
    assert len(lines) == 5
