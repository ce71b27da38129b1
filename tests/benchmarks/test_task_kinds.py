"""A new task kind is a new module and registry entries: the runner, unchanged, trains, selects,
evaluates and records it (the example of docs/extending.md)."""

import json

import pytest

from benchmarks.registry import DATASETS, METHODS, BenchmarkDataset, MethodEntry
from benchmarks.runner import RunConfig, run
from benchmarks.task import TASKS
from generators.errors import UsageError
from tests.conftest import TOY_TINY_FINGERPRINT


@pytest.fixture
def supervised_kind():
    TASKS.register("supervised", "docs.examples.task_kind_example:SupervisedTask")
    DATASETS.register("toy-supervised", BenchmarkDataset(
        "toy-supervised", "toy", inputs=("image",), label="centre", label_kind="vector",
        metrics=("pixel_err",), headline="pixel_err", kind="supervised", targets=8,
        fingerprints={"tiny": TOY_TINY_FINGERPRINT}))
    METHODS.register("linear-supervised", MethodEntry(
        "linear-supervised", "tests.benchmarks.linear_method:LinearMethod", datasets=(),
        kinds=("supervised",), steps=4))
    yield
    METHODS.unregister("linear-supervised")
    DATASETS.unregister("toy-supervised")
    TASKS.unregister("supervised")


def test_a_new_kind_runs_through_the_unchanged_runner(supervised_kind, tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    path = run(RunConfig("linear-supervised", "toy-supervised", steps=4, eval_every=2,
                         out=str(tmp_path / "runs")), log=lambda m: None)
    record = json.loads(path.read_text())
    assert set(record["metrics"]) == {"val_ic", "test_ic", "test_cc"}
    assert record["fingerprint"] == TOY_TINY_FINGERPRINT and record["config"]["best_step"] in (2, 4)
    assert record["curves"]["validation"]["x"] == [2, 4]
    assert record["metrics"]["test_cc"]["pixel_err"] > 0
    with pytest.raises(UsageError, match="--da does not apply"):
        run(RunConfig("linear-supervised", "toy-supervised", out=str(tmp_path / "r2"), da=True),
            log=lambda m: None)
    with pytest.raises(UsageError, match="eval-dataset"):  # another kind's test splits
        run(RunConfig("linear-supervised", "toy-supervised", out=str(tmp_path / "r3"), eval_dataset="toy"),
            log=lambda m: None)


def test_a_kind_refuses_options_it_does_not_take(supervised_kind, tmp_path):
    DATASETS.register("toy-bad", BenchmarkDataset(
        "toy-bad", "toy", inputs=("image",), label="centre", label_kind="vector", metrics=("pixel_err",),
        headline="pixel_err", kind="supervised", options={"points": 3}))
    try:
        with pytest.raises(UsageError, match="options its kind 'supervised' does not take"):
            run(RunConfig("linear-supervised", "toy-bad", out=str(tmp_path)), log=lambda m: None)
    finally:
        DATASETS.unregister("toy-bad")


def test_a_regression_run_can_be_tested_on_another_regression_dataset(tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    toy = DATASETS.get("toy")
    for name, config, seed in (("toy-seed1", {}, 1), ("toy-big", {"image_size": 16}, 2)):
        DATASETS.register(name, BenchmarkDataset(
            name, "toy", inputs=("image",), label="centre", label_kind="vector", metrics=("pixel_err",),
            headline="pixel_err", config=config, seed=seed, context_range=toy.context_range,
            eval_context=toy.eval_context, targets=toy.targets, tasks_per_batch=toy.tasks_per_batch))
    try:
        cfg = RunConfig("context-mean", "toy", out=str(tmp_path / "runs"), eval_dataset="toy-seed1")
        record = json.loads(run(cfg, log=lambda m: None).read_text())
        own = json.loads(run(RunConfig("context-mean", "toy", out=str(tmp_path / "own")),
                             log=lambda m: None).read_text())
        assert record["eval_dataset"]["dataset"] == "toy-seed1"
        assert record["eval_dataset"]["fingerprint"] != record["fingerprint"] == TOY_TINY_FINGERPRINT
        assert record["metrics"]["val_ic"] == own["metrics"]["val_ic"]  # selection on the own data
        assert record["metrics"]["test_cc"] != own["metrics"]["test_cc"]
        with pytest.raises(UsageError, match="eval-dataset toy-big: its test_ic samples are"):
            run(RunConfig("context-mean", "toy", out=str(tmp_path / "big"), eval_dataset="toy-big"),
                log=lambda m: None)
        DATASETS.unregister("toy-big")  # another config where toy-big's data is: refused, not used
        DATASETS.register("toy-big", BenchmarkDataset(
            "toy-big", "toy", inputs=("image",), label="centre", label_kind="vector", metrics=("pixel_err",),
            headline="pixel_err", seed=2))
        with pytest.raises(UsageError, match=r"holds another config \(image_size\) than benchmark dataset"):
            run(RunConfig("context-mean", "toy", out=str(tmp_path / "big2"), eval_dataset="toy-big"),
                log=lambda m: None)
    finally:
        DATASETS.unregister("toy-seed1")
        DATASETS.unregister("toy-big")
