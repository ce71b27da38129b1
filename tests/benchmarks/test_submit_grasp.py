"""Grasp submissions: a run's saved scores, submitted, give back its error rates exactly (the
closed-loop accuracies cannot come from a file, and the record says so); bad files are refused with
one line and exit 2, and nothing is written."""

from __future__ import annotations

import dataclasses
import json

import pytest

from benchmarks.cli import main
from benchmarks.grasp.task import CLOSED_LOOP
from benchmarks.registry import DATASETS, METHODS
from benchmarks.runner import RunConfig, run
from leaderboard.records import load_record
from tests.benchmarks.submit_cli import refused, submit

DATASET = "letters"


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    return tmp_path_factory.mktemp("submit-grasp-home")


@pytest.fixture(scope="module")
def grasp_run(home, tmp_path_factory):
    """A two-step ConDex run (it reads its context) on the tiny Letters, its scores saved. The error
    rate is taken at K = 2 here, below the largest K (3 at tiny, where the targets start): a context
    of K rows and targets after the largest are then apart, as at small (10 and 20)."""
    bench = DATASETS.get(DATASET)
    DATASETS.unregister(DATASET)
    DATASETS.register(DATASET, dataclasses.replace(bench, eval_context=2))
    mp = pytest.MonkeyPatch()
    mp.setenv("MVSUITE_HOME", str(home))
    cfg = RunConfig("condex", DATASET, steps=2, out=str(tmp_path_factory.mktemp("runs")), threads=1,
                    hparams=dict(METHODS.get("condex").smoke), save_predictions=True)
    record = run(cfg, log=lambda m: None)
    mp.undo()
    yield record, cfg.predictions_path(".jsonl")
    DATASETS.unregister(DATASET)
    DATASETS.register(DATASET, bench)


def _lines(grasp_run) -> list[str]:
    return grasp_run[1].read_text().splitlines()


def test_submitting_a_grasp_run_gives_its_error_rates_exactly(grasp_run, home, tmp_path, monkeypatch, capsys):
    record_path, predictions = grasp_run
    ran = load_record(record_path)
    out = tmp_path / "submitted.json"
    code, captured = submit(monkeypatch, home, capsys, str(predictions), "--dataset", DATASET, "--out",
                            str(out), "--method", "condex")
    assert code == 0, captured.err
    submitted = load_record(out)
    tests = {s for s in ran.metrics if s != "val_ic"}
    assert tests == {"test_ic", "test_cc"}
    assert submitted.metrics == {s: {"grasp_error_rate": ran.metrics[s]["grasp_error_rate"]} for s in tests}
    assert submitted.metric_info == {"grasp_error_rate": ran.metric_info["grasp_error_rate"]}
    # what a file of scores cannot carry is named in the record, not left out silently
    not_rescored = set(submitted.config["not_rescored"])
    assert set(CLOSED_LOOP) <= not_rescored == set(ran.metric_info) - {"grasp_error_rate"}
    assert submitted.submission["format"] == "mvsuite-grasp-scores-jsonl"
    assert submitted.config["eval_context"] == 2
    # each line: 2 context rows, the target the fourth of its object's drawn rows (K 2 < largest 3)
    entries = [json.loads(line) for line in predictions.read_text().splitlines()[1:]]
    assert {len(e["context"]) for e in entries} == {2} and {e["target"] for e in entries} == {0}
    # the report takes the run's record and the submission's side by side
    code = main(["report", str(record_path), str(out), "--out", str(tmp_path / "board")])
    assert code == 0 and "2 records accepted, 0 rejected" in capsys.readouterr().out


def test_the_scores_are_what_is_scored(grasp_run, home, tmp_path, monkeypatch, capsys):
    """Every score flipped (s -> 1 - s) flips every thresholded prediction: the rate becomes 1 - rate."""
    ran = load_record(grasp_run[0])
    lines = _lines(grasp_run)
    flipped = [lines[0]]
    for line in lines[1:]:
        entry = json.loads(line)
        assert entry["score"] != 0.5
        flipped.append(json.dumps({**entry, "score": 1.0 - entry["score"]}))
    path = tmp_path / "flipped.jsonl"
    path.write_text("\n".join(flipped) + "\n")
    out = tmp_path / "flipped.json"
    code, captured = submit(monkeypatch, home, capsys, str(path), "--dataset", DATASET, "--out", str(out))
    assert code == 0, captured.err
    for split, values in load_record(out).metrics.items():
        assert values["grasp_error_rate"] == pytest.approx(1.0 - ran.metrics[split]["grasp_error_rate"])


def _edit(lines: list[str], n: int, **change) -> list[str]:
    return lines[:n] + [json.dumps({**json.loads(lines[n]), **change})] + lines[n + 1:]


def test_bad_grasp_files_are_refused(grasp_run, home, tmp_path, monkeypatch, capsys):
    lines = _lines(grasp_run)
    head = json.loads(lines[0])
    cases = {
        "fingerprint e": [json.dumps({**head, "fingerprint": "e" * 64}), *lines[1:]],
        "predictions for dataset 'bottles'": [json.dumps({**head, "dataset": "bottles"}), *lines[1:]],
        "not a mvsuite-predictions header for grasp": [json.dumps({**head, "kind": "regression"}),
                                                       *lines[1:]],
        "missing (first:": lines[:-1],
        "duplicate (split, draw, sample, target)": [*lines, lines[-1]],
        "is not one of the pinned": _edit(lines, 1, sample=10_000),
        "non-finite value nan": _edit(lines, 2, score=float("nan")),
        "non-finite value inf": _edit(lines, 2, score=float("inf")),
        "is not a probability in [0, 1]": _edit(lines, 3, score=1.5),
        "is not a number": _edit(lines, 3, score=[0.5]),
        "expected exactly the keys": _edit(lines, 1, prediction=[0.5]),
        "not JSON": [lines[0], "{oops", *lines[2:]],
        "predicted from contexts": _edit(lines, 1, context=[0]),
    }
    for expected, text in cases.items():
        err = refused(monkeypatch, home, capsys, tmp_path, "\n".join(text) + "\n", DATASET)
        assert expected in err, (expected, err)
    err = refused(monkeypatch, home, capsys, tmp_path, "\n".join(lines) + "\n", DATASET, suffix=".csv")
    assert "are a .jsonl file" in err
