"""scripts/published_records.py: a published record and a run folder's are one file, two names."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "published_records.py"
_spec = importlib.util.spec_from_file_location("published_records", SCRIPT)
published_records = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(published_records)

PINS = {("shapenet1d", "small"): "a" * 64, ("mcms-pbr", "small"): "b" * 64,
        ("mcms-occlusion", "small"): "c" * 64}


def _record(path: Path, dataset: str, fingerprint: str, **extra) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"dataset": dataset, "preset": "small", "fingerprint": fingerprint, **extra}))
    return path


def test_records_go_to_the_board_under_their_published_names(tmp_path):
    record = _record(tmp_path / "runs" / "cnp,aggregator=ca+da" / "shapenet1d-small" / "seed-1.json",
                     "shapenet1d", "a" * 64)
    (tmp_path / "runs" / "maml" / "pascal1d-small").mkdir(parents=True)  # no record: nothing copied
    _record(record.with_name("seed-1.one-draw.json"), "shapenet1d", "a" * 64)  # set aside: not a record
    done = subprocess.run([sys.executable, str(SCRIPT), "publish", "runs", "--board", "board"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    published = tmp_path / "board" / "results" / "cnp,aggregator=ca+da--shapenet1d-small--seed-1.json"
    assert [p.name for p in published.parent.iterdir()] == [published.name]
    assert published.read_text() == record.read_text()


def test_restore_brings_back_only_missing_records_on_the_pinned_data(tmp_path):
    results = tmp_path / "board" / "results"
    _record(results / "maml--shapenet1d-small--seed-0.json", "shapenet1d", "a" * 64)
    _record(results / "cnp--shapenet1d-small--seed-1.json", "shapenet1d", "0" * 64)  # older data
    _record(results / "gaml--mcms-pbr-on-mcms-occlusion-small--seed-2.json", "mcms-pbr", "b" * 64,
            eval_dataset={"dataset": "mcms-occlusion", "fingerprint": "c" * 64})
    _record(results / "gaml--mcms-pbr-on-mcms-occlusion-small--seed-1.json", "mcms-pbr", "b" * 64,
            eval_dataset={"dataset": "mcms-occlusion", "fingerprint": "0" * 64})  # tested on older data
    kept = tmp_path / "runs" / "maml" / "shapenet1d-small" / "seed-0.json"
    kept.parent.mkdir(parents=True)
    kept.write_text("mine")

    runs, board = tmp_path / "runs", tmp_path / "board"
    assert published_records.restore(runs, board, "shapenet1d-small", PINS) == []
    assert kept.read_text() == "mine"
    restored = published_records.restore(runs, board, "mcms-*", PINS)
    assert [p.relative_to(runs).as_posix() for p in restored] == [
        "gaml/mcms-pbr-on-mcms-occlusion-small/seed-2.json"]


def test_restore_skips_records_scored_on_another_number_of_draws(tmp_path):
    results = tmp_path / "board" / "results"
    _record(results / "maml--shapenet1d-small--seed-0.json", "shapenet1d", "a" * 64)  # one draw
    _record(results / "cnp--shapenet1d-small--seed-0.json", "shapenet1d", "a" * 64, config={"eval_draws": 10})
    _record(results / "gaml--mcms-pbr-small--seed-0.json", "mcms-pbr", "b" * 64, config={})
    runs = tmp_path / "runs"
    restored = published_records.restore(runs, tmp_path / "board", "*", PINS, {"shapenet1d": 10})
    assert sorted(p.relative_to(runs).as_posix() for p in restored) == [
        "cnp/shapenet1d-small/seed-0.json", "gaml/mcms-pbr-small/seed-0.json"]


def test_publishing_needs_a_run_folder(tmp_path):
    done = subprocess.run([sys.executable, str(SCRIPT), "publish", "missing"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "not a run folder" in done.stderr
