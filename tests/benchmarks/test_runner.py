"""The runner end to end on the toy benchmark: generation on demand, records, resume."""

import dataclasses
import json
import shutil

import numpy as np
import pytest
import torch

from benchmarks.registry import DATASETS, METHODS, methods_for
from benchmarks.regression.episodes import eval_batches
from benchmarks.runner import Interrupted, RunConfig, _check_hparams, ensure_dataset, run
from benchmarks.task_index import TaskIndex
from generators.errors import UsageError
from tests.conftest import TOY_TINY_FINGERPRINT


def test_tiny_presets_reproduce_their_pinned_fingerprints(tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path))
    for name in DATASETS.names():
        bench = DATASETS.get(name)
        if "tiny" in bench.fingerprints:
            assert (
                ensure_dataset(bench, "tiny", log=lambda m: None).card.fingerprint
                == bench.fingerprints["tiny"]
            )
    assert DATASETS.get("toy").fingerprints["tiny"] == TOY_TINY_FINGERPRINT


def test_context_mean_record_matches_a_direct_computation(tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    messages = []
    path = run(RunConfig("context-mean", "toy", out=str(tmp_path / "runs")), log=messages.append)
    assert any("generating it" in m for m in messages)
    record = json.loads(path.read_text())
    assert record["fingerprint"] == TOY_TINY_FINGERPRINT and record["preset"] == "tiny"
    assert set(record["metrics"]) == {"val_ic", "test_ic", "test_cc"}
    assert (
        record["headline"] == "pixel_err" and record["metric_info"]["pixel_err"]["higher_is_better"] is False
    )

    bench = DATASETS.get("toy")
    dataset = ensure_dataset(bench, "tiny", log=lambda m: None)

    def direct(split: str, draws: int) -> float:
        index = TaskIndex(dataset, split, ["image"], "centre")
        errors = []
        for batch in eval_batches(index, bench.eval_context, bench.targets, bench.tasks_per_batch, draws):
            mean = batch.context_y.numpy().mean(axis=1, keepdims=True)
            errors.append(np.linalg.norm(batch.target_y.numpy() - mean, axis=-1).ravel())
        return float(np.concatenate(errors).mean())

    # the tests average the benchmark's eval_draws (2 for toy) draws of each task; validation one
    assert bench.eval_draws == 2 and record["config"]["eval_draws"] == 2
    assert record["metrics"]["test_cc"]["pixel_err"] == pytest.approx(direct("test_cc", 2))
    assert record["metrics"]["test_cc"]["pixel_err"] != pytest.approx(direct("test_cc", 1))
    assert record["metrics"]["val_ic"]["pixel_err"] == pytest.approx(direct("val_ic", 1))


def test_records_are_not_overwritten_without_resume(tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    cfg = RunConfig("context-mean", "toy", out=str(tmp_path / "runs"))
    run(cfg, log=lambda m: None)
    with pytest.raises(UsageError, match="exists"):
        run(cfg, log=lambda m: None)


def test_sigterm_checkpoints_and_resume_matches_an_uninterrupted_run(tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    whole = run(
        RunConfig("linear-test", "toy", steps=6, eval_every=2, out=str(tmp_path / "a")), log=lambda m: None
    )
    cut = RunConfig(
        "linear-test", "toy", steps=6, eval_every=2, out=str(tmp_path / "b"), hparams={"sigterm_at": 3}
    )
    with pytest.raises(Interrupted, match="step 3"):
        run(cut, log=lambda m: None)
    assert (cut.checkpoint_dir() / "last.pt").exists() and not cut.record_path().exists()
    resumed = run(cut, resume=True, log=lambda m: None)
    a, b = json.loads(whole.read_text()), json.loads(resumed.read_text())
    assert a["metrics"] == b["metrics"] and a["config"]["best_step"] == b["config"]["best_step"]
    assert a["metrics"]["test_ic"]["pixel_err"] > 0
    # the validation curve: every validation's val_ic headline, the ones before the stop included
    assert a["curves"]["validation"] == b["curves"]["validation"]
    curve = a["curves"]["validation"]
    assert curve["metric"] == "pixel_err" and curve["x"] == [2, 4, 6] and len(curve["splits"]["val_ic"]) == 3
    best = curve["x"][int(np.argmin(curve["splits"]["val_ic"]))]
    assert a["config"]["best_step"] == best and a["metrics"]["val_ic"]["pixel_err"] == pytest.approx(
        min(curve["splits"]["val_ic"]))


def test_a_crash_loses_only_the_steps_since_the_last_validation(tmp_path, monkeypatch):
    from tests.benchmarks.linear_method import LinearMethod

    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    whole = run(
        RunConfig("linear-test", "toy", steps=6, eval_every=2, out=str(tmp_path / "a")), log=lambda m: None
    )
    step = LinearMethod.train_step

    def crashing(self, batch):  # as a kill -9 would: no handler runs, nothing is saved on the way out
        out = step(self, batch)
        if self.steps == 5:
            raise RuntimeError("crash at step 5")
        return out

    cut = RunConfig("linear-test", "toy", steps=6, eval_every=2, out=str(tmp_path / "b"))
    with monkeypatch.context() as patch:
        patch.setattr(LinearMethod, "train_step", crashing)
        with pytest.raises(RuntimeError, match="crash at step 5"):
            run(cut, log=lambda m: None)
    saved = torch.load(cut.checkpoint_dir() / "last.pt", weights_only=True)
    assert saved["state"]["step"] == 4 and not cut.record_path().exists()
    resumed = run(cut, resume=True, log=lambda m: None)
    a, b = json.loads(whole.read_text()), json.loads(resumed.read_text())
    assert a["metrics"] == b["metrics"] and a["config"]["best_step"] == b["config"]["best_step"]
    assert a["curves"]["validation"] == b["curves"]["validation"]


def test_resume_refuses_a_record_or_checkpoint_made_with_other_hyperparameters(tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    cfg = RunConfig("linear-test", "toy", steps=4, eval_every=2, out=str(tmp_path / "runs"))
    run(cfg, log=lambda m: None)
    assert run(cfg, resume=True, log=lambda m: None) == cfg.record_path()  # the same run: skipped
    other = RunConfig("linear-test", "toy", steps=4, eval_every=2, out=str(tmp_path / "runs"),
                      hparams={"lr": 0.5})
    other.record_path().parent.mkdir(parents=True)  # where an old record of another version would sit
    shutil.copy(cfg.record_path(), other.record_path())
    with pytest.raises(UsageError, match=r"other hyperparameters \(lr 0.01 -> 0.5\); delete it"):
        run(other, resume=True, log=lambda m: None)
    # a record without a name (written before the method had it) ran with the method's default
    for path in cfg.record_path(), other.record_path():
        record = json.loads(path.read_text())
        del record["config"]["lr"]
        path.write_text(json.dumps(record))
    assert run(cfg, resume=True, log=lambda m: None) == cfg.record_path()
    with pytest.raises(UsageError, match="other hyperparameters"):
        run(other, resume=True, log=lambda m: None)

    cut = RunConfig("linear-test", "toy", steps=6, eval_every=2, out=str(tmp_path / "b"),
                    hparams={"sigterm_at": 3})
    with pytest.raises(Interrupted):
        run(cut, log=lambda m: None)
    changed = RunConfig("linear-test", "toy", steps=6, eval_every=2, out=str(tmp_path / "b"),
                        hparams={"sigterm_at": 3, "lr": 0.5})
    shutil.copytree(cut.checkpoint_dir(), changed.checkpoint_dir())
    with pytest.raises(UsageError, match="last.pt was made with other hyperparameters"):
        run(changed, resume=True, log=lambda m: None)


def _pairs() -> list[tuple[str, str]]:
    """Every (method, dataset) pair, except that the MCMS variants beyond the first are run with one
    pose method only (their data differs, the code path does not; each costs a generation), and a
    test-only set (clevr10) is not trained on: it is an --eval-dataset (tests/benchmarks/discovery)."""
    pairs = []
    for d in DATASETS.names():
        methods = methods_for(d)
        if DATASETS.get(d).options.get("test_only"):
            continue
        if DATASETS.get(d).kind == "pose" and d != "mcms-occlusion":
            methods = methods[:1]
        if DATASETS.get(d).kind == "fewshot-pose" and d != "fewshot-pbr":  # the same, for chapter 5
            methods = methods[:1]
        pairs += [(m, d) for m in methods]
    return pairs


@pytest.fixture(scope="module")
def shared_home(tmp_path_factory):
    """One $MVSUITE_HOME for the pair runs: each tiny dataset is generated once."""
    return tmp_path_factory.mktemp("home")


@pytest.mark.parametrize("method,dataset", _pairs())
def test_every_registered_pair_trains_and_evaluates(method, dataset, tmp_path, monkeypatch, shared_home):
    monkeypatch.setenv("MVSUITE_HOME", str(shared_home))
    entry = METHODS.get(method)
    path = run(
        RunConfig(
            method, dataset, steps=min(entry.steps, 3), out=str(tmp_path / "runs"), hparams=dict(entry.smoke)
        ),
        log=lambda m: None,
    )
    record = json.loads(path.read_text())
    bench = DATASETS.get(dataset)
    data = ensure_dataset(bench, "tiny", log=lambda m: None)
    assert all(np.isfinite(v) for split in record["metrics"].values() for v in split.values())
    assert set(record["metrics"]) == {"val_ic", "test_ic", "test_cc"} & set(data.splits)
    assert all(set(split) <= set(bench.metrics) and bench.headline in split
               for split in record["metrics"].values())
    if bench.kind == "pose":  # one row per category of each test split, as the card counts them
        assert {s: set(v) for s, v in record["per_category"].items()} == {
            s: set(data.card.splits()[s]["categories"]) for s in ("test_ic", "test_cc")}


def test_the_context_size_curve_scores_nested_contexts_on_fixed_targets(tmp_path, monkeypatch):
    from benchmarks.regression.episodes import curve_batches

    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    record = json.loads(run(RunConfig("context-mean", "toy", out=str(tmp_path / "runs")),
                            log=lambda m: None).read_text())
    curve = record["curves"]["context_size"]
    bench = DATASETS.get("toy")
    index = TaskIndex(ensure_dataset(bench, "tiny", log=lambda m: None), "test_cc", ["image"], "centre")
    assert curve["metric"] == "pixel_err" and curve["x"] == list(range(1, index.max_context(25) + 1))
    batches = list(curve_batches(index, max(curve["x"]), bench.targets, bench.tasks_per_batch,
                                 bench.eval_draws))
    assert len(batches) == 2  # toy: 2 draws of one batch of 4 tasks
    for i, k in enumerate(curve["x"]):  # context-mean predicts the mean of the first k context labels
        errors = [np.linalg.norm(b.target_y.numpy() - b.context_y[:, :k].numpy().mean(1, keepdims=True),
                                 axis=-1) for b in batches]
        assert curve["splits"]["test_cc"][i] == pytest.approx(float(np.concatenate(errors, None).mean()))
    assert record.get("clustering") is None  # context-mean has no task representation


def test_a_pose_run_can_be_tested_on_another_variant(tmp_path, monkeypatch, shared_home):
    monkeypatch.setenv("MVSUITE_HOME", str(shared_home))
    entry = METHODS.get("gaml")
    cfg = RunConfig("gaml", "mcms-pbr", steps=2, out=str(tmp_path / "runs"), hparams=dict(entry.smoke),
                    eval_dataset="mcms-occlusion")
    record = json.loads(run(cfg, log=lambda m: None).read_text())
    occlusion = ensure_dataset(DATASETS.get("mcms-occlusion"), "tiny", log=lambda m: None)
    assert record["eval_dataset"] == {"dataset": "mcms-occlusion", "fingerprint": occlusion.card.fingerprint}
    assert record["fingerprint"] == DATASETS.get("mcms-pbr").fingerprints["tiny"]
    assert set(record["per_category"]["test_cc"]) == set(occlusion.card.splits()["test_cc"]["categories"])
    assert "mcms-pbr-on-mcms-occlusion" in str(cfg.record_path()) and record["config"]["threads"] == 1
    assert record["metrics"]["test_cc"]["kp_l1"] > 0
    # the diagnostics script reads the run back: with the true segmentation and offsets the voting
    # and the rigid fit give the true pose, so every image passes ADD(-S)-0.1d
    from scripts.pose_diagnostics import diagnose

    report = diagnose(cfg.record_path(), "test_cc")
    assert report["both true"][0] < 1e-4 and report["both true"][1] == 1.0
    assert report["zero_offset_error"].shape == (9,)
    assert report["zero_offset_l1"] > 0
    # and scores training objects of the training set (not --eval-dataset's), all or a few of them
    every, two = diagnose(cfg.record_path(), "train"), diagnose(cfg.record_path(), "train", objects=2)
    assert every["both true"][1] == 1.0 and 0 < two["images"] < every["images"]
    with pytest.raises(UsageError, match="eval-dataset"):
        run(RunConfig("cnp", "distractor", steps=1, out=str(tmp_path / "r2"), eval_dataset="mcms-pbr"),
            log=lambda m: None)


def test_model_selection_breaks_headline_ties_with_the_tiebreak_metric():
    from benchmarks.runner import _better_checkpoint

    up_down = (True, False)  # accuracy: higher is better; ADD in metres: lower is better
    assert _better_checkpoint((0.0, 0.2), (None, None), up_down)  # the first checkpoint
    assert _better_checkpoint((0.0, 0.15), (0.0, 0.2), up_down)  # same accuracy, smaller ADD
    assert not _better_checkpoint((0.0, 0.25), (0.0, 0.2), up_down)
    assert _better_checkpoint((0.1, 0.3), (0.0, 0.2), up_down)  # the headline decides first
    assert not _better_checkpoint((0.0, 0.1), (0.1, 0.2), up_down)
    assert not _better_checkpoint((0.5, None), (0.5, None), (True, True))  # no tiebreak: the first wins
    assert DATASETS.get("mcms-occlusion").tiebreak == "add_or_add_s"


def test_resume_refuses_a_checkpoint_of_another_step_budget_naming_the_field(tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    cut = RunConfig("linear-test", "toy", steps=6, eval_every=2, out=str(tmp_path / "runs"),
                    hparams={"sigterm_at": 5})
    with pytest.raises(Interrupted, match="step 5"):
        run(cut, log=lambda m: None)
    for changes, field in (({"steps": 4}, "steps 6, not 4"), ({"steps": 8}, "steps 6, not 8"),
                           ({"eval_every": 3}, "eval_every 2, not 3")):
        other = dataclasses.replace(cut, **changes)
        with pytest.raises(UsageError, match=field):
            run(other, resume=True, log=lambda m: None)
    assert not cut.record_path().exists()
    record = json.loads(run(cut, resume=True, log=lambda m: None).read_text())  # the same options: fine
    assert record["steps"] == 6 and record["curves"]["validation"]["x"] == [2, 4, 6]


def test_precision_is_part_of_the_run_its_record_and_its_label(tmp_path, monkeypatch):
    from benchmarks import environment

    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    if not environment.runs_bf16("cpu"):  # a CPU without oneDNN's bfloat16 (no AVX-512): one line, exit 2
        with pytest.raises(UsageError, match="--precision bf16: cpu has no bfloat16 support"):
            run(RunConfig("linear-test", "toy", steps=2, out=str(tmp_path / "none"), precision="bf16"),
                log=lambda m: None)
        assert not (tmp_path / "none").exists()
        monkeypatch.setattr(environment, "runs_bf16", lambda device: True)  # torch's reference kernels
    plain = run(RunConfig("linear-test", "toy", steps=2, out=str(tmp_path / "runs")), log=lambda m: None)
    bf16 = run(RunConfig("linear-test", "toy", steps=2, out=str(tmp_path / "runs"), precision="bf16"),
               log=lambda m: None)
    a, b = json.loads(plain.read_text()), json.loads(bf16.read_text())
    assert a["config"]["precision"] == "fp32" and b["config"]["precision"] == "bf16"
    assert a["label"] == "linear-test" and b["label"] == "linear-test (bf16)"
    assert plain.parent != bf16.parent and bf16.parent.parent.name == "linear-test@bf16"
    with pytest.raises(UsageError, match="--precision must be"):
        run(RunConfig("linear-test", "toy", out=str(tmp_path / "r"), precision="fp16"), log=lambda m: None)
    auto = RunConfig("linear-test", "toy", steps=2, out=str(tmp_path / "auto"), precision="auto")
    record = json.loads(run(auto, log=lambda m: None).read_text())
    from benchmarks.environment import native_bf16

    assert record["config"]["precision"] == ("bf16" if native_bf16("cpu") else "fp32")


def test_negative_seeds_and_workers_are_usage_errors_before_anything_is_written(tmp_path):
    for cfg in (RunConfig("linear-test", "toy", seed=-1, out=str(tmp_path)),
                RunConfig("linear-test", "toy", workers=-1, out=str(tmp_path)),
                RunConfig("linear-test", "toy", eval_every=-2, out=str(tmp_path))):
        with pytest.raises(UsageError):
            run(cfg, log=lambda m: None)
    assert not any(tmp_path.iterdir())


def test_a_run_refuses_data_whose_bytes_differ_from_the_card_naming_the_shard(tmp_path, monkeypatch):
    from benchmarks import runner

    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    data = ensure_dataset(DATASETS.get("toy"), "tiny", log=lambda m: None)
    shard = next(s for s in data.card.shards if s.split == "train")
    path = tmp_path / "home" / "datasets" / "toy-tiny" / shard.file
    raw = bytearray(path.read_bytes())
    raw[len(raw) // 2] ^= 0x01  # one bit of one label or pixel
    path.write_bytes(bytes(raw))
    monkeypatch.setattr(runner, "_VERIFIED", set())  # a fresh process
    cfg = RunConfig("linear-test", "toy", steps=2, out=str(tmp_path / "runs"))
    with pytest.raises(UsageError, match=rf"{shard.file}: sha256 differs from the card.*mvgen verify"):
        run(cfg, log=lambda m: None)
    assert not cfg.record_path().exists() and not cfg.checkpoint_dir().exists()


def test_a_hyperparameter_the_task_resolved_is_compared_as_requested(tmp_path):
    # few-shot references=0 runs with the dataset's 20 and records both: asking 0 again is the same run
    recorded = {"references": 20, "references_requested": 0, "lr": 0.01}
    _check_hparams(tmp_path / "r.json", recorded, {"references": 0, "lr": 0.01}, {})
    with pytest.raises(UsageError, match=r"references 0 -> 20"):
        _check_hparams(tmp_path / "r.json", recorded, {"references": 20, "lr": 0.01}, {})
