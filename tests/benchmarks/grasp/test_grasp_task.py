"""The grasp kind on the tiny Letters and Bottles: seeded training batches, fixed nested evaluation
draws, the closed loop executing the method's choice in the object's simulator, and the command
line's refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from baselines.api import GraspBatch, TaskSpec
from baselines.grasp.method import GraspMethod
from benchmarks.cli import main
from benchmarks.grasp.closed_loop import CLOSED_LOOP_STREAM, _candidates, run_closed_loop, simulators
from benchmarks.grasp.episodes import eval_batches
from benchmarks.grasp.task import GraspTask
from benchmarks.registry import DATASETS, BenchmarkDataset
from benchmarks.runner import ensure_dataset
from benchmarks.sampling import eval_rng
from benchmarks.task import Plan, options_of
from generators.errors import UsageError


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    return tmp_path_factory.mktemp("home")


@pytest.fixture
def letters(home, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    bench = DATASETS.get("letters")
    return bench, GraspTask(bench, ensure_dataset(bench, "tiny", log=lambda m: None), Plan())


class FirstCandidate(GraspMethod):
    """Prefers the first target of a batch; records the context sizes it was shown."""

    name, version = "first-candidate", "0"

    def __init__(self) -> None:
        super().__init__(TaskSpec((1, 32, 32), 1, "binary"))
        self.contexts: list[int] = []

    def predict(self, batch: GraspBatch) -> torch.Tensor:
        self.contexts.append(batch.context_depth.shape[1])
        q = torch.zeros_like(batch.target_z)
        q[:, 0] = 1.0
        return q


def test_training_batches_are_a_function_of_seed_and_step_with_k_in_the_training_range(letters):
    bench, task = letters
    a, b = task.train_episodes(0, 50, 0), task.train_episodes(0, 50, 7)
    torch.testing.assert_close(a[7].context_depth, b[0].context_depth)
    torch.testing.assert_close(a[7].target_y, b[0].target_y)
    ks = {a[i].context_depth.shape[1] for i in range(50)}
    # tiny objects have 4 trials: K is drawn from 0-15 and clamped to 3, so that a target is left
    assert ks == {0, 1, 2, 3}
    batch = a[3]
    assert batch.target_depth.shape[2:] == (1, 32, 32) and batch.target_y.shape[-1] == 1
    assert set(batch.target_y.unique().tolist()) <= {0.0, 1.0}
    assert batch.target_depth.shape[1] == bench.targets


def test_evaluation_draws_are_fixed_and_nested_with_contexts_apart_from_targets(letters):
    _, task = letters
    index = task.indexes["test_cc"]
    first, again = next(eval_batches(index, 3, 10)), next(eval_batches(index, 3, 10))
    torch.testing.assert_close(first.context_depth, again.context_depth)
    assert first.context_depth.shape[:2] == (len(index), 3) and first.target_depth.shape[1] == 1
    order = eval_rng(0).permutation(index.tasks[0])
    crops, z, y = index.arrays(order)
    torch.testing.assert_close(first.context_z[0], torch.from_numpy(z[:3]))
    torch.testing.assert_close(first.target_y[0], torch.from_numpy(y[3:]))


def test_evaluate_scores_the_headline_on_validation_and_everything_on_the_tests(letters):
    _, task = letters
    method = FirstCandidate()
    assert set(task.evaluate(method, "val_ic", "cpu")) == {"grasp_error_rate"}
    scores = task.evaluate(method, "test_ic", "cpu")
    assert set(scores) == {"grasp_error_rate", "grasp_accuracy", "grasp_accuracy_accumulated"}
    extras, _ = task.analyses(method, "cpu")
    assert extras["curves"]["context_size"]["x"] == [0, 1, 2, 3]
    assert extras["curves"]["closed_loop_trial"]["x"] == [1, 2, 3, 4]


def test_the_closed_loop_executes_the_chosen_candidate_in_the_objects_own_simulator(letters):
    _, task = letters
    index = task.indexes["test_ic"]
    method = FirstCandidate()
    loop = run_closed_loop(method, index, context=2, candidates=5, device="cpu", tasks=[0])
    trials = 4
    assert loop.outcomes["fixed"].shape == (1, trials)
    # the fixed context is 2 recorded trials throughout; the accumulated one grows by one a trial
    assert method.contexts == [2] * trials + list(range(trials))
    # replayed by hand: the first candidate of each trial, executed in a fresh simulator
    make, _ = simulators(index)
    sim = make(0)
    offers = _candidates(sim.depth(), sim.camera, trials, 5, eval_rng(0, (CLOSED_LOOP_STREAM,)), "object 0")
    replay = [sim.execute(grasps[0]).success for grasps in offers]
    sim.close()
    assert loop.outcomes["fixed"][0].tolist() == replay
    assert loop.accuracy("fixed") == pytest.approx(np.mean(replay))


def test_the_bottles_closed_loop_runs_in_mujoco(home, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    bench = DATASETS.get("bottles")
    task = GraspTask(bench, ensure_dataset(bench, "tiny", log=lambda m: None), Plan())
    make, trials = simulators(task.indexes["test_cc"])
    assert type(make(0)).__name__ == "BottleSim" and trials == 4
    loop = run_closed_loop(FirstCandidate(), task.indexes["test_cc"], 1, 3, "cpu", tasks=[0, 1])
    assert loop.outcomes["accumulated"].shape == (2, 4)


def test_bad_options_are_usage_errors_before_any_data_is_read():
    bench = DATASETS.get("letters")
    with pytest.raises(UsageError, match="candidates"):
        options_of(GraspTask, BenchmarkDataset(**{**bench.__dict__, "options": {"candidates": 0}}))
    with pytest.raises(UsageError, match="does not take"):
        options_of(GraspTask, BenchmarkDataset(**{**bench.__dict__, "options": {"points": 3}}))


@pytest.mark.parametrize("argv", [
    ["--method", "condex", "--dataset", "letters", "--hparam", "context=-1"],
    ["--method", "condex", "--dataset", "letters", "--hparam", "lr=-1"],
    ["--method", "igml", "--dataset", "bottles", "--hparam", "adapt=some"],
    ["--method", "condex", "--dataset", "distractor"],
    ["--method", "dexnet-homogeneous", "--dataset", "letters"],
    ["--method", "cnp", "--dataset", "bottles"],
    ["--method", "dexnet", "--dataset", "letters", "--da"],
])
def test_bad_values_are_one_line_and_exit_2_with_nothing_written(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    assert main(["run", *argv, "--out", str(tmp_path / "runs"), "--quiet"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mvbench: error: "), lines
    assert not (tmp_path / "runs").exists() and not (tmp_path / "home").exists()


def test_condex_on_letters_runs_with_no_other_flag_making_the_data_first(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    monkeypatch.chdir(tmp_path)
    assert main(["run", "--method", "condex", "--dataset", "letters"]) == 0
    assert "generating it" in capsys.readouterr().err
    record = json.loads((tmp_path / "runs" / "condex" / "letters-tiny" / "seed-0.json").read_text())
    assert record["headline"] == "grasp_error_rate"
    assert set(record["metrics"]["test_cc"]) == set(DATASETS.get("letters").metrics)
    assert record["fingerprint"] == DATASETS.get("letters").fingerprints["tiny"]
    assert record["curves"]["context_size"]["x"] == [0, 1, 2, 3]


def test_dexnet_homogeneous_trains_on_the_twin_and_tests_on_the_heterogeneous_objects(home, tmp_path,
                                                                                      monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    assert main(["run", "--method", "dexnet-homogeneous", "--dataset", "letters-homogeneous",
                 "--eval-dataset", "letters", "--steps", "2", "--out", str(tmp_path), "--quiet"]) == 0
    record = json.loads(next(tmp_path.rglob("seed-0.json")).read_text())
    assert record["dataset"] == "letters-homogeneous"
    assert record["eval_dataset"]["fingerprint"] == DATASETS.get("letters").fingerprints["tiny"]
    twin = ensure_dataset(DATASETS.get("letters-homogeneous"), "tiny", log=lambda m: None)
    assert twin.card.config["homogeneous"] and twin.card.fingerprint == record["fingerprint"]
