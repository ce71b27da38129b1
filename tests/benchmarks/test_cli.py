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
        "| context-mean (floor) | 2 |" in table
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


def test_augmentation_flags_that_do_not_apply_exit_2_with_one_line_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "runs"
    cases = [
        ["--method", "cnp", "--dataset", "distractor", "--dr"],
        ["--method", "cnp", "--dr"],  # every dataset of cnp is checked before the first run
        ["--method", "context-mean", "--dataset", "toy", "--da"],
        ["--method", "cnp", "--dataset", "pascal1d", "--mr", "--hparam", "mr_beta=0.001"],
        ["--method", "context-mean", "--dataset", "pascal1d", "--mr"],
    ]
    for argv in cases:
        capsys.readouterr()
        assert main(["run", *argv, "--out", str(out), "--quiet"]) == 2, argv
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("mvbench: error: "), (argv, err)
    assert not out.exists()


SMOKE_CNP = [w for pair in ("dim=32", "width=8", "label_embedding=8", "heads=2") for w in ("--hparam", pair)]


def test_run_with_da_and_ta_records_the_flags_curves_and_clustering_and_report_shows_them(tmp_path, capsys):
    from leaderboard.records import load_record

    runs, board = tmp_path / "runs", tmp_path / "board"
    argv = ["run", "--method", "cnp", "--dataset", "distractor", "--steps", "3", *SMOKE_CNP, "--da", "--ta",
            "--out", str(runs), "--quiet"]
    assert main(argv) == 0
    path = runs / "cnp,dim=32,heads=2,label_embedding=8,width=8+da+ta" / "distractor-tiny" / "seed-0.json"
    record = load_record(path)  # validated on reading
    assert {k: record.config[k] for k in ("da", "ta", "mr", "dr")} == {"da": True, "ta": True, "mr": False,
                                                                         "dr": False}
    assert record.label == "cnp (max, dim=32, heads=2, label_embedding=8, width=8) + DA + TA"
    curve = record.curves["context_size"]
    assert curve["metric"] == "pixel_err" and curve["x"][0] == 1
    assert set(curve["splits"]) == {"test_ic", "test_cc"}
    assert record.clustering["categories"] == 3 and set(record.clustering["scores"]) == {
        "cluster_ari", "mutual_info", "silhouette", "calinski_harabasz", "davies_bouldin"}
    before = path.read_bytes()
    capsys.readouterr()
    assert main([*argv, "--resume"]) == 0  # a finished run is left alone
    assert "nothing to resume" in capsys.readouterr().err and path.read_bytes() == before
    assert main(["report", str(runs), "--out", str(board)]) == 0
    readme = (board / "README.md").read_text()
    assert "| cnp (max, dim=32, heads=2, label\\_embedding=8, width=8) + DA + TA | 1 |" in readme
    assert "against context size K" in readme and "Task representations by category" in readme
    svg = (board / "distractor-tiny-context-size.svg").read_text()
    assert svg.startswith("<svg") and svg.count("<circle") == len(curve["x"]) * 2  # a point per K and split
