"""The few-shot pose kind on the tiny MCMS pbr set: fixed reference draws apart from the queries,
every method and ablation through `mvbench run`, the segmentor cache, and the refusals."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

from baselines.sa6d.method import Gen6DLike
from benchmarks.cli import main
from benchmarks.fewshot import protocol
from benchmarks.fewshot.index import FewShotIndex
from benchmarks.fewshot.task import FewShotTask
from benchmarks.registry import DATASETS, FEWSHOT, METHODS
from benchmarks.runner import ensure_dataset
from benchmarks.task import options_of
from generators.errors import UsageError


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    return tmp_path_factory.mktemp("home")


@pytest.fixture
def pbr(home, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    return ensure_dataset(DATASETS.get("fewshot-pbr"), "tiny", log=lambda m: None)


def _mvbench(*argv: str) -> tuple[int, list[str]]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["run", *argv, "--quiet"])
    return code, err.getvalue().strip().splitlines()


def test_farthest_point_sampling_spreads_the_viewpoints():
    axes = np.vstack([np.eye(3), -np.eye(3)])
    near = axes[0] + [0, 0.01, 0]
    directions = np.vstack([axes, near / np.linalg.norm(near)])
    chosen = protocol.farthest_views(directions, 6, np.random.default_rng(0))
    assert len(set(chosen)) == 6 and not ({0, 6} <= set(chosen))  # never the near-duplicate pair
    R = np.stack([np.eye(3)] * 2)
    assert np.allclose(protocol.viewpoints(R, np.array([[0, 0, 2.0], [1.0, 0, 0]])), [[0, 0, -1], [-1, 0, 0]])


def test_queries_are_never_references_nor_in_their_scenes(pbr):
    for split in ("val_ic", "test_ic", "test_cc"):
        index = FewShotIndex(pbr, split)
        again = FewShotIndex(pbr, split)
        for task in range(len(index)):
            for selection in ("random", "fps"):
                draw = index.draw(task, index.available(task), selection)
                assert not set(draw.queries) & set(draw.references)
                assert not set(index.scene[draw.queries]) & set(index.scene[draw.references])
                assert len(draw.queries) >= 1 and len(set(draw.references)) == len(draw.references)
                same = again.draw(task, index.available(task), selection)  # fixed draws
                assert np.array_equal(draw.references, same.references)
                assert np.array_equal(draw.queries, same.queries)
            with pytest.raises(UsageError, match="images outside its query scenes"):
                index.draw(task, index.available(task) + 1, "random")


def test_the_seed_draws_the_references_and_never_the_queries(pbr):
    """The issue's seeds are the reference draw and the segmentor's training: a seed draws its own
    references (reproducibly; seed 0 the stream every earlier record used) and the same queries."""
    index = FewShotIndex(pbr, "test_ic")
    differ = 0
    for task in range(len(index)):
        n = index.available(task) // 2
        for selection in ("random", "fps"):
            zero, one = index.draw(task, n, selection), index.draw(task, n, selection, seed=1)
            assert np.array_equal(zero.queries, one.queries)
            assert np.array_equal(one.references, index.draw(task, n, selection, seed=1).references)
            assert np.array_equal(zero.references, index.draw(task, n, selection, seed=0).references)
            differ += not np.array_equal(zero.references, one.references)
    assert differ > 0


def test_the_run_s_seed_reaches_the_task_s_draws(pbr):
    bench = DATASETS.get("fewshot-pbr")
    plan = FewShotTask.plan(bench, {}, 1, Gen6DLike.defaults, {"references": 1}, "tiny", None)
    task = FewShotTask(bench, pbr, plan)

    def references():
        return {s: [d.references.tolist() for d in ds] for s, ds in task.draws.items()}

    zero = references()
    task.train_episodes(0, 1, 0)
    assert references() == zero
    task.train_episodes(1, 1, 0)
    assert references() != zero


SMOKE = [("sa6d", ablation) for ablation in ("none", "no-rpm", "no-rfm", "icp-only")] + [
    ("gen6d-like", d) for d in (0.0, 0.1, 0.5)]


@pytest.mark.parametrize("method,value", SMOKE)
def test_every_method_and_ablation_runs(method, value, pbr, tmp_path):
    smoke = dict(METHODS.get(method).smoke)
    key = "ablation" if method == "sa6d" else "diameter"
    argv = ["--method", method, "--dataset", "fewshot-pbr", "--preset", "tiny", "--steps", "1",
            "--out", str(tmp_path), "--hparam", f"{key}={json.dumps(value) if key == 'diameter' else value}",
            *[a for k, v in smoke.items() for a in ("--hparam", f"{k}={v}")]]
    code, lines = _mvbench(*argv)
    assert code == 0, lines
    (record_path,) = Path(tmp_path).rglob("seed-0.json")
    record = json.loads(record_path.read_text())
    for split in ("val_ic", "test_ic", "test_cc"):
        metrics = record["metrics"][split]
        assert 0 <= metrics["add_or_add_s_acc_0.1"] <= metrics["add_or_add_s_acc_0.3"] <= 1
        for error in ("add", "add_s"):  # Table 5.2's columns; ADD-S is never above ADD
            assert 0 <= metrics[f"{error}_acc_0.1"] <= metrics[f"{error}_acc_0.3"] <= 1
        assert metrics["add_acc_0.3"] <= metrics["add_s_acc_0.3"]
        assert all(np.isfinite(v) for v in metrics.values())
        assert metrics["latency_s"] == pytest.approx(sum(metrics[f"latency_{s}_s"] for s in
                                                         ("segmentation", "adaptation", "registration",
                                                          "refinement")))
        assert ("ari" in metrics) == (method == "sa6d")
    assert record["config"]["references"] == 2  # tiny: every object has 2 images outside its queries
    assert set(record["per_category"]["test_cc"]) == {"laptop"}
    if method == "sa6d":
        assert any("base segmentor" in line for line in lines)


def test_the_base_segmentor_is_trained_once_and_reused(pbr, tmp_path):
    smoke = [a for k, v in METHODS.get("sa6d").smoke.items() for a in ("--hparam", f"{k}={v}")]
    common = ["--method", "sa6d", "--dataset", "fewshot-pbr", "--steps", "2", "--eval-every", "2", *smoke]
    common += ["--seeds", "7"]
    assert _mvbench(*common, "--out", str(tmp_path / "a"), "--hparam", "ablation=no-rfm")[0] == 0
    code, lines = _mvbench(*common, "--out", str(tmp_path / "b"), "--hparam", "ablation=icp-only")
    assert code == 0 and any("cached, trained no further" in line for line in lines), lines
    first, second = (json.loads(next(Path(tmp_path, d).rglob("seed-7.json")).read_text())["config"]
                     for d in ("a", "b"))
    assert not first["segmentor_cached"] and second["segmentor_cached"]
    assert first["segmentor_fingerprint"] == second["segmentor_fingerprint"]
    # the run that loads it names the step the segmentor was selected at, not its own bookkeeping
    assert first["segmentor_step"] == first["best_step"] == second["segmentor_step"] == 2


@pytest.mark.parametrize("hparam,message", [("references=3", "allows at most 2"),
                                             ("ablation=nope", "ablation takes one of"),
                                             ("selection=best", "selection takes one of")])
def test_bad_values_are_one_line_and_exit_2(hparam, message, pbr, tmp_path):
    code, lines = _mvbench("--method", "sa6d", "--dataset", "fewshot-pbr", "--out", str(tmp_path),
                           "--hparam", hparam)
    assert code == 2 and len(lines) <= 2 and message in lines[-1], lines
    assert lines[-1].startswith("mvbench: error: ")
    assert not any(Path(tmp_path).rglob("*.json")) and not any(Path(tmp_path).rglob("*.pt"))


def test_too_many_references_is_refused_before_any_data_is_made(tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path / "home"))
    code, lines = _mvbench("--method", "sa6d", "--dataset", "fewshot-pbr", "--eval-dataset",
                           "fewshot-occlusion", "--out", str(tmp_path / "runs"), "--hparam", "references=3")
    assert code == 2 and lines[-1].startswith("mvbench: error: references=3: a test object of "
                                              "fewshot-occlusion at tiny has only 2 images"), lines
    assert not (tmp_path / "home").exists() and not (tmp_path / "runs").exists()


@pytest.mark.parametrize("name", FEWSHOT)
def test_the_registered_reference_limits_are_the_pinned_data_s(name, home, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(home))
    bench = DATASETS.get(name)
    options = options_of(FewShotTask, bench)
    dataset = ensure_dataset(bench, "tiny", log=lambda m: None)
    assert dataset.card.fingerprint == bench.fingerprints["tiny"]
    indexes = [FewShotIndex(dataset, s, options.query_scenes, options.max_queries)
               for s in ("test_ic", "test_cc") if s in dataset.splits]
    assert options.max_references["tiny"] == min(ix.available(t) for ix in indexes for t in range(len(ix)))


def test_run_with_no_other_flag_says_what_it_does(pbr, tmp_path):
    code, lines = _mvbench("--method", "sa6d", "--out", str(tmp_path))
    assert code == 0, lines
    assert any("fewshot-pbr: test objects" in line and "2 random references each (the default" in line
               for line in lines), lines
    assert any(line.startswith("base segmentor ") for line in lines), lines
    (record,) = Path(tmp_path).rglob("seed-0.json")
    assert "fewshot-pbr-tiny" in str(record)


def test_the_gt_mask_setting_hands_over_each_object_s_own_visible_mask(pbr):
    index = FewShotIndex(pbr, "test_ic")
    visible = pbr.read_table("test_ic", ["px_count_visib"]).column("px_count_visib").to_pylist()
    for task in range(len(index)):
        draw = index.draw(task, index.available(task), "random")
        plain, masked = index.episode(task, draw), index.episode(task, draw, masks=True)
        assert plain.ref_masks is None and plain.query_masks is None
        for mask, row, slot in zip(masked.ref_masks, draw.references, draw.reference_slots, strict=True):
            assert mask.sum() == visible[row][slot] >= protocol.MIN_VISIBLE
        for mask, row in zip(masked.query_masks, draw.queries, strict=True):
            assert mask.sum() == visible[row][0]


def test_sa6d_with_the_true_masks_runs_and_reports_no_segmentation(pbr, tmp_path):
    smoke = [a for k, v in METHODS.get("sa6d").smoke.items() for a in ("--hparam", f"{k}={v}")]
    code, lines = _mvbench("--method", "sa6d", "--dataset", "fewshot-pbr", "--preset", "tiny", "--steps", "1",
                           "--out", str(tmp_path), "--hparam", "masks=gt", *smoke)
    assert code == 0, lines
    record = json.loads(next(Path(tmp_path).rglob("seed-0.json")).read_text())
    assert record["label"].startswith("sa6d (GT masks") and record["config"]["true_masks"]
    for split in ("test_ic", "test_cc"):
        metrics = record["metrics"][split]
        assert "ari" not in metrics and metrics["latency_adaptation_s"] < 0.5
        assert 0 <= metrics["add_or_add_s_acc_0.1"] <= 1
