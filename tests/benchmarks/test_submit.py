"""`mvbench submit`: a run's saved predictions, submitted, give back the run's own metrics exactly;
bad files are refused with one line and exit 2, and nothing is written."""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import pytest

from benchmarks.registry import METHODS
from benchmarks.runner import RunConfig, run
from leaderboard.records import load_record
from tests.benchmarks.submit_cli import refused
from tests.benchmarks.submit_cli import submit as _submit

POSE = "mcms-toy"  # the quickest pose benchmark to make


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    return tmp_path_factory.mktemp("submit-home")


@pytest.fixture(scope="module")
def toy_run(home, tmp_path_factory):
    """A linear-test run on the toy benchmark (2 draws per test task) with its predictions saved."""
    mp = pytest.MonkeyPatch()
    mp.setenv("MVSUITE_HOME", str(home))
    out = tmp_path_factory.mktemp("runs")
    cfg = RunConfig("linear-test", "toy", steps=4, out=str(out), save_predictions=True)
    record = run(cfg, log=lambda m: None)
    mp.undo()
    return record, cfg.predictions_path(".jsonl")


@pytest.fixture(scope="module")
def pose_run(home, tmp_path_factory):
    """A two-step gaml run on mcms-toy tiny with its predictions saved. The registry's pin is set to
    the data made here: what is checked is the scoring, not the recipe (whose pins move with it)."""
    from benchmarks.registry import DATASETS
    from benchmarks.runner import ensure_dataset

    mp = pytest.MonkeyPatch()
    mp.setenv("MVSUITE_HOME", str(home))
    bench = DATASETS.get(POSE)
    made = ensure_dataset(bench, "tiny", log=lambda m: None).card.fingerprint
    DATASETS.unregister(POSE)
    DATASETS.register(POSE, dataclasses.replace(bench, fingerprints={**bench.fingerprints, "tiny": made}))
    out = tmp_path_factory.mktemp("pose-runs")
    cfg = RunConfig("gaml", POSE, steps=2, out=str(out), hparams=dict(METHODS.get("gaml").smoke),
                    save_predictions=True)
    record = run(cfg, log=lambda m: None)
    mp.undo()
    yield record, cfg.predictions_path(".csv")
    DATASETS.unregister(POSE)
    DATASETS.register(POSE, bench)


def test_submitting_a_regression_run_gives_its_metrics_exactly(toy_run, home, tmp_path, monkeypatch, capsys):
    record_path, predictions = toy_run
    ran = load_record(record_path)
    out = tmp_path / "submitted.json"
    code, _ = _submit(monkeypatch, home, capsys, str(predictions), "--dataset", "toy", "--out", str(out),
                      "--method", "linear-test")
    assert code == 0
    submitted = load_record(out)
    assert submitted.metrics == {s: v for s, v in ran.metrics.items() if s != "val_ic"}
    assert submitted.fingerprint == ran.fingerprint and submitted.eval_draws == ran.eval_draws == 2
    assert submitted.metric_info == ran.metric_info
    assert submitted.submission["format"] == "mvsuite-predictions-jsonl"
    assert "not_rescored" not in submitted.config  # a regression file carries every metric
    assert ran.submission is None  # a run's own record is self-reported


def test_submitting_a_pose_run_gives_its_metrics_exactly(pose_run, home, tmp_path, monkeypatch, capsys):
    record_path, predictions = pose_run
    ran = load_record(record_path)
    out = tmp_path / "pose.json"
    code, err = _submit(monkeypatch, home, capsys, str(predictions), "--dataset", POSE,
                        "--fingerprint", ran.fingerprint[:16], "--out", str(out))
    assert code == 0, err
    submitted = load_record(out)
    # kp_l1 is the method's own keypoint-offset error: nothing a pose file can carry
    own = {s: {m: v for m, v in values.items() if m != "kp_l1"} for s, values in ran.metrics.items()
           if s != "val_ic"}
    assert submitted.metrics == own and submitted.per_category.keys() == ran.per_category.keys()
    assert set(submitted.config["not_rescored"]) == {"kp_l1"}  # the record says what it lacks
    for split, categories in ran.per_category.items():
        assert submitted.per_category[split] == {
            c: {m: v for m, v in values.items() if m != "kp_l1"} for c, values in categories.items()}


def test_pose_ids_are_those_of_mvgen_export_bop(pose_run, home, tmp_path, monkeypatch):
    """Each CSV line names the exported image that is our (split, row)."""
    from benchmarks.registry import DATASETS
    from benchmarks.runner import ensure_dataset
    from generators.bop import bop_image_ids, export_bop

    monkeypatch.setenv("MVSUITE_HOME", str(home))
    dataset = ensure_dataset(DATASETS.get(POSE), "tiny", log=lambda m: None)
    export_bop(dataset, tmp_path / "bop", splits=["test_cc"])
    ids = bop_image_ids(dataset)
    seen = 0
    for folder in (tmp_path / "bop" / "test_cc").iterdir():
        source = json.loads((folder / "scene_source.json").read_text())
        gt = json.loads((folder / "scene_gt.json").read_text())
        for im, where in source.items():
            assert ids[(where["split"], where["index"])] == (int(folder.name), int(im), gt[im][0]["obj_id"])
            seen += 1
    assert seen == dataset.num_rows("test_cc")


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines()


def _refused(monkeypatch, home, capsys, tmp_path, text: str, *extra: str, suffix=".jsonl", dataset="toy"):
    return refused(monkeypatch, home, capsys, tmp_path, text, dataset, *extra, suffix=suffix)


def _edit(lines: list[str], n: int, **change) -> list[str]:
    entry = json.loads(lines[n])
    entry.update(change)
    return lines[:n] + [json.dumps(entry)] + lines[n + 1:]


def test_bad_regression_files_are_refused(toy_run, home, tmp_path, monkeypatch, capsys):
    lines = _lines(toy_run[1])
    head = json.loads(lines[0])
    other = json.dumps({**head, "fingerprint": "e" * 64})
    cases = {
        "fingerprint e": [other, *lines[1:]],
        "missing (first:": lines[:-1],
        "duplicate (split, draw, sample, target)": [*lines, lines[-1]],
        "is not one of the pinned": _edit(lines, 1, sample=10_000),
        "non-finite value nan": _edit(lines, 2, prediction=[float("nan"), 1.0]),
        "expected 2 numbers, got 3 values": _edit(lines, 3, prediction=[1.0, 2.0, 3.0]),
        "not JSON": [lines[0], "{oops", *lines[2:]],
        "not a mvsuite-predictions header": ['{"a": 1}', *lines[1:]],
        "predicted from contexts": _edit(lines, 1, context=[0]),
    }
    for expected, text in cases.items():
        err = _refused(monkeypatch, home, capsys, tmp_path, "\n".join(text) + "\n")
        assert expected in err, (expected, err)
    assert "line 1 is not JSON" in _refused(monkeypatch, home, capsys, tmp_path, "\x00\x01 binary\n")


def test_bad_pose_files_are_refused(pose_run, home, tmp_path, monkeypatch, capsys):
    record_path, predictions = pose_run
    fp = load_record(record_path).fingerprint[:12]
    lines = _lines(predictions)
    first = lines[1].split(",")
    cases = {
        "not a BOP results CSV": ["scene_id,im_id,obj_id,R,t", *lines[1:]],
        "missing (first:": lines[:-1],
        "duplicate (scene_id, im_id, obj_id)": [*lines, lines[1]],
        "is not one of the pinned": [lines[0], ",".join([first[0], "999", *first[2:]]), *lines[2:]],
        "non-finite value inf": [lines[0], ",".join([*first[:5], "inf 0 0", first[6]]), *lines[2:]],
        "R: expected 9 numbers, got 8": [lines[0], ",".join([*first[:4], " ".join(first[4].split()[:8]),
                                                            *first[5:]]), *lines[2:]],
    }
    for expected, text in cases.items():
        err = _refused(monkeypatch, home, capsys, tmp_path, "\n".join(text) + "\n", "--fingerprint", fp,
                       suffix=".csv", dataset=POSE)
        assert expected in err, (expected, err)
    # an image of the split that is a context of its episode, never a target: not one to predict
    from benchmarks.registry import DATASETS
    from benchmarks.runner import ensure_dataset
    from generators.bop import bop_image_ids

    monkeypatch.setenv("MVSUITE_HOME", str(home))
    ids = bop_image_ids(ensure_dataset(DATASETS.get(POSE), "tiny", log=lambda m: None))
    targets = {tuple(int(v) for v in line.split(",")[:3]) for line in lines[1:]}
    context = next(v for (split, _), v in sorted(ids.items())
                   if split.startswith("test") and v not in targets)
    line = ",".join([*map(str, context), *first[3:]])
    err = _refused(monkeypatch, home, capsys, tmp_path, "\n".join([*lines, line]) + "\n", "--fingerprint", fp,
                   suffix=".csv", dataset=POSE)
    assert f"({', '.join(map(str, context))}) is not one of the pinned" in err
    err = _refused(monkeypatch, home, capsys, tmp_path, "\n".join(lines) + "\n", "--fingerprint", "e" * 12,
                   suffix=".csv", dataset=POSE)
    assert "is not the pinned" in err
    err = _refused(monkeypatch, home, capsys, tmp_path, "\n".join(lines) + "\n", suffix=".csv",
                   dataset=POSE)
    assert "pass --fingerprint" in err


def test_a_record_is_never_overwritten_and_the_suffix_must_fit_the_kind(toy_run, home, tmp_path, monkeypatch,
                                                                        capsys):
    taken = tmp_path / "taken.json"
    taken.write_text("mine")
    code, captured = _submit(monkeypatch, home, capsys, str(toy_run[1]), "--dataset", "toy",
                             "--out", str(taken))
    assert code == 2 and "exists" in captured.err and taken.read_text() == "mine"
    csv_copy = tmp_path / "p.csv"
    shutil.copy(toy_run[1], csv_copy)
    code, captured = _submit(monkeypatch, home, capsys, str(csv_copy), "--dataset", "toy",
                             "--out", str(tmp_path / "x.json"))
    assert code == 2 and "are a .jsonl file" in captured.err
