"""mvbench sweep end to end on tiny Distractor: the same records as sequential `mvbench run`s, on
local workers and on a local Ray cluster; skipping, restoring published records, a killed sweep,
retries."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from benchmarks.cli import main
from benchmarks.runner import RunConfig, prepare
from benchmarks.sweep.executors import LocalExecutor
from benchmarks.sweep.schedule import SweepRun, run_all
from benchmarks.sweep.table import LiveTable
from benchmarks.sweep.worker import RunTask
from tests.conftest import ROOT

CNP_SMOKE = {"dim": 32, "width": 8, "label_embedding": 8, "heads": 2}
WALL_CLOCK = ("train_seconds", "eval_seconds", "date")


def _spec(tmp_path, seeds=(0, 1), cnp_steps=3) -> str:
    path = tmp_path / "tiny.toml"
    path.write_text(f"""
out = "{tmp_path / 'runs'}"
publish = "{tmp_path / 'board'}"
seeds = {list(seeds)}
jobs = 2
threads = 1
steps = {{ distractor = {{ cnp = {cnp_steps} }} }}

[[grid]]
dataset = "distractor"
method = "context-mean"

[[grid]]
dataset = "distractor"
method = "cnp"
hparams = {{ dim = 32, width = 8, label_embedding = 8, heads = 2 }}
""")
    return str(path)


def _records(folder) -> dict[str, dict]:
    out = {}
    for path in sorted(folder.glob("*/*/seed-*.json")):
        record = json.loads(path.read_text())
        out[str(path.relative_to(folder))] = {k: v for k, v in record.items() if k not in WALL_CLOCK}
    return out


@pytest.fixture(scope="module")
def sequential(tmp_path_factory):
    """The four runs of the tiny sweep as `mvbench run` commands, one after the other."""
    out = tmp_path_factory.mktemp("sequential")
    with pytest.MonkeyPatch.context() as mp:  # the session's home, as the autouse fixture gives tests
        mp.setenv("MVSUITE_HOME", str(tmp_path_factory.getbasetemp() / "mvsuite-home"))
        for seed in ("0", "1"):
            common = ["--dataset", "distractor", "--seeds", seed, "--threads", "1", "--out", str(out),
                      "--quiet"]
            assert main(["run", "--method", "context-mean", *common]) == 0
            hparams = [a for k, v in CNP_SMOKE.items() for a in ("--hparam", f"{k}={v}")]
            assert main(["run", "--method", "cnp", "--steps", "3", *common, *hparams]) == 0
    return _records(out)


def test_a_local_sweep_writes_the_records_of_sequential_runs_skips_them_after_and_restores_published_ones(
        tmp_path, sequential, capsys):
    spec = _spec(tmp_path)
    assert main(["sweep", spec, "--jobs", "2"]) == 0
    out = capsys.readouterr().out
    assert len(sequential) == 4 and _records(tmp_path / "runs") == sequential
    assert "4 runs done, 0 failed, 0 done before" in out and "tables changed: " in out
    assert "distractor-tiny.csv" in out and "context-mean  test_cc pixel_err" in out
    assert len(list((tmp_path / "board" / "results").glob("*.json"))) == 4

    mtimes = {p: p.stat().st_mtime_ns for p in (tmp_path / "runs").glob("*/*/seed-*.json")}
    assert main(["sweep", spec]) == 0  # all done: nothing runs, nothing changes
    assert "0 runs done, 0 failed, 4 done before" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in mtimes} == mtimes

    # a fresh clone: the published records stand for the runs and are restored, not run again
    for path in mtimes:
        path.unlink()
    assert main(["sweep", spec, "--dry-run"]) == 0
    assert capsys.readouterr().out.count("  published ") == 4
    assert main(["sweep", spec]) == 0
    assert "0 runs done, 0 failed, 4 done before" in capsys.readouterr().out
    assert _records(tmp_path / "runs") == sequential


@pytest.mark.slow
def test_a_sweep_on_a_local_ray_cluster_writes_the_records_of_sequential_runs(tmp_path, sequential, capsys):
    pytest.importorskip("ray")
    assert main(["sweep", _spec(tmp_path), "--executor", "ray"]) == 0
    assert _records(tmp_path / "runs") == sequential
    assert "4 runs done" in capsys.readouterr().out


@pytest.mark.slow
def test_a_killed_sweep_started_again_repeats_no_finished_run_and_resumes_the_cut_one(tmp_path, capsys):
    spec = _spec(tmp_path, seeds=(0,), cnp_steps=20)  # a checkpoint every 2 steps
    first = tmp_path / "runs" / "context-mean" / "distractor-tiny" / "seed-0.json"
    cnp = RunConfig("cnp", "distractor", out=str(tmp_path / "runs"), hparams=CNP_SMOKE)
    sweep = subprocess.Popen([sys.executable, "-m", "benchmarks.cli", "sweep", spec, "--jobs", "1"], cwd=ROOT,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not (first.exists() and (cnp.checkpoint_dir() / "last.pt").exists()):
            assert sweep.poll() is None and time.monotonic() < deadline
            time.sleep(0.1)
    finally:
        os.killpg(sweep.pid, signal.SIGKILL)  # the sweep and its worker, with no chance to checkpoint
        sweep.wait()
    assert not cnp.record_path().exists()
    finished = first.read_bytes()
    assert main(["sweep", spec, "--dry-run"]) == 0
    assert "  resume at " in capsys.readouterr().out  # the cut run, from its last checkpoint
    assert main(["sweep", spec]) == 0
    err = capsys.readouterr().err
    assert first.read_bytes() == finished and "context-mean/distractor-tiny/seed-0: started" not in err
    assert cnp.record_path().exists() and "resuming cnp" in (cnp.checkpoint_dir() / "sweep.log").read_text()


class _Handle:
    def __init__(self, task) -> None:
        self.task = task


class _Flaky:
    """An executor whose runs fail as told: ``fails[id]`` times, then succeed."""

    def __init__(self, fails: dict[str, int]) -> None:
        self.fails, self.started = fails, []

    def start(self, task, cpus):
        self.started.append(task.cfg.seed)
        return _Handle(task)

    def wait(self, handles, timeout):
        out = []
        for handle in handles:
            seed = handle.task.cfg.seed
            failing = self.fails.get(seed, 0) > 0
            self.fails[seed] = self.fails.get(seed, 0) - 1
            out.append((handle, ("failed", "worker died (signal SIGKILL)") if failing else ("done", "")))
        return out

    def stop(self, handles):
        pass


def test_a_failed_run_is_run_again_once_and_one_failing_twice_is_reported_without_stopping_others(tmp_path):
    runs = [SweepRun(f"seed-{s}", prepare(RunConfig("context-mean", "distractor", seed=s, out=str(tmp_path))))
            for s in range(3)]
    executor = _Flaky({0: 1, 1: 5})
    run_all(runs, executor, 1, LiveTable(runs))
    assert executor.started == [0, 0, 1, 1, 2]  # a failed run goes back to the head of the queue
    assert [(r.state, r.attempts) for r in runs] == [("done", 2), ("failed", 2), ("done", 1)]
    assert runs[1].error == "worker died (signal SIGKILL)"


def test_a_local_worker_that_dies_is_a_failure_of_its_run(tmp_path):
    cfg = RunConfig("cnp", "distractor", steps=2000, threads=1, out=str(tmp_path), hparams=CNP_SMOKE)
    executor = LocalExecutor()
    process = executor.start(RunTask(cfg))
    os.kill(process.pid, signal.SIGKILL)  # as the kernel's OOM killer or a native crash would
    assert executor.wait([process], 30) == [(process, ("failed", "worker died (signal SIGKILL)"))]
    assert not cfg.record_path().exists()
