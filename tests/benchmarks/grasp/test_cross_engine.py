"""The closed loop executed in another simulator than the dataset's (Bottles: trained on mujoco's
trials, executed in pybullet), its record entries, and the option's refusals."""

from __future__ import annotations

import dataclasses
import json

import pytest

from benchmarks.cli import main
from benchmarks.grasp.closed_loop import CLOSED_LOOP_STREAM, _candidates, run_closed_loop, simulators
from benchmarks.grasp.task import CROSS, GraspTask
from benchmarks.registry import DATASETS
from benchmarks.runner import ensure_dataset
from benchmarks.sampling import eval_rng
from benchmarks.task import Plan, options_of
from generators.errors import UsageError
from tests.benchmarks.grasp.test_grasp_task import FirstCandidate


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    return tmp_path_factory.mktemp("home")


@pytest.fixture
def bottles(home, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    bench = DATASETS.get("bottles")
    return bench, GraspTask(bench, ensure_dataset(bench, "tiny", log=lambda m: None), Plan())


def test_the_bottles_closed_loop_replays_in_pybullet_on_pybullets_own_depth_image(bottles):
    _, task = bottles
    index = task.indexes["test_cc"]
    make, trials = simulators(index, "pybullet")
    sim = make(0)
    assert type(sim).__name__ == "BulletBottleSim"
    # the same bottle, at the pose its mujoco trials were recorded in
    mujoco = simulators(index)[0](0)
    assert mujoco.bottle.physics() == sim.bottle.physics()
    T = sim._object_pose()
    assert (T[:3, :3] @ sim.com_in_base + T[:3, 3]) == pytest.approx(mujoco.data.xipos[mujoco.body], abs=1e-6)
    method = FirstCandidate()
    loop = run_closed_loop(method, index, context=2, candidates=4, device="cpu", tasks=[0], engine="pybullet")
    assert method.contexts == [2] * trials + list(range(trials))
    offers = _candidates(sim.depth(), sim.camera, trials, 4, eval_rng(0, (CLOSED_LOOP_STREAM,)), "object 0")
    replay = [sim.execute(grasps[0]).success for grasps in offers]
    sim.close()
    assert loop.outcomes["fixed"][0].tolist() == replay


def test_a_bottles_evaluation_records_the_cross_engine_accuracies(bottles):
    bench, task = bottles
    assert set(CROSS) <= set(bench.metrics) and task.options.cross_engine == "pybullet"
    scores = task.evaluate(FirstCandidate(), "test_ic", "cpu")
    assert set(scores) == set(bench.metrics)
    assert all(0 <= scores[m] <= 1 for m in CROSS)
    assert task.record_config["cross_engine"] == "pybullet"
    assert task.metric_info()["grasp_accuracy_cross"]["label"] == "closed-loop accuracy in pybullet"
    extras, _ = task.analyses(FirstCandidate(), "cpu")
    assert extras["curves"]["closed_loop_trial_cross"]["metric"] == "grasp_accuracy_cross_accumulated"


def _with(name: str, **options) -> object:
    bench = DATASETS.get(name)
    return dataclasses.replace(bench, options={**bench.options, **options})


@pytest.mark.parametrize("bench, message", [
    (_with("bottles", cross_engine="gazebo"), "unknown simulator"),
    (_with("bottles", cross_engine="mujoco"), "own simulator"),
    (_with("letters", cross_engine="mujoco"), "cannot be built in mujoco"),
    (dataclasses.replace(DATASETS.get("letters"), metrics=DATASETS.get("bottles").metrics), "names no"),
])
def test_bad_cross_engines_are_usage_errors_before_any_data_is_read(bench, message):
    with pytest.raises(UsageError, match=message):
        options_of(GraspTask, bench)
        GraspTask.plan(bench, {}, 1, {}, {}, "tiny", None)


def test_condex_on_bottles_writes_the_cross_engine_metrics_in_its_record(home, tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    assert main(["run", "--method", "condex", "--dataset", "bottles", "--steps", "2", "--hparam", "dim=8",
                 "--hparam", "width=4", "--hparam", "hidden=8", "--out", str(tmp_path), "--quiet"]) == 0
    record = json.loads(next(tmp_path.rglob("seed-0.json")).read_text())
    for split in ("test_ic", "test_cc"):
        assert set(CROSS) <= set(record["metrics"][split])
    assert record["config"]["cross_engine"] == "pybullet"


def test_an_eval_dataset_whose_objects_cannot_cross_is_one_line_and_exit_2(home, tmp_path, monkeypatch,
                                                                           capsys):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    assert main(["run", "--method", "condex", "--dataset", "bottles", "--eval-dataset", "letters",
                 "--steps", "1", "--out", str(tmp_path / "runs"), "--quiet"]) == 2
    errors = [m for m in capsys.readouterr().err.strip().splitlines() if m.startswith("mvbench: error: ")]
    # after the datasets are made (the test objects' recipe is known from their card), before any run
    assert len(errors) == 1 and "--eval-dataset letters" in errors[0] and "pybullet" in errors[0], errors
    assert not (tmp_path / "runs").exists()
