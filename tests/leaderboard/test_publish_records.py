"""scripts/publish_records.sh and restore_records (scripts/reproduce_lib.sh): one record, two names."""

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _bash(script: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-c", script], cwd=cwd, capture_output=True, text=True)


def test_records_go_to_the_board_under_their_published_names_and_come_back(tmp_path):
    record = tmp_path / "runs" / "cnp,aggregator=ca+da" / "shapenet1d-small" / "seed-1.json"
    record.parent.mkdir(parents=True)
    record.write_text('{"steps": 900}')
    (tmp_path / "runs" / "maml" / "pascal1d-small").mkdir(parents=True)  # no record: nothing copied
    done = subprocess.run(["bash", str(ROOT / "scripts/publish_records.sh"), "runs", "board"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    published = tmp_path / "board" / "results" / "cnp,aggregator=ca+da--shapenet1d-small--seed-1.json"
    assert [p.name for p in published.parent.iterdir()] == [published.name]
    assert published.read_text() == record.read_text()

    # A fresh clone: the published record is restored into the run folder for --resume; a record
    # already there is kept, and other datasets' records are left out.
    (tmp_path / "board" / "results" / "gaml--mcms-occlusion-small--seed-0.json").write_text("{}")
    kept = tmp_path / "fresh" / "maml" / "shapenet1d-small" / "seed-0.json"
    kept.parent.mkdir(parents=True)
    kept.write_text("mine")
    (tmp_path / "board" / "results" / "maml--shapenet1d-small--seed-0.json").write_text("published")
    lib = ROOT / "scripts" / "reproduce_lib.sh"
    done = _bash(f'source "{lib}" fresh fresh board; restore_records shapenet1d-small', tmp_path)
    assert done.returncode == 0, done.stderr
    restored = sorted(str(p.relative_to(tmp_path / "fresh")) for p in (tmp_path / "fresh").rglob("*.json"))
    assert restored == ["cnp,aggregator=ca+da/shapenet1d-small/seed-1.json",
                        "maml/shapenet1d-small/seed-0.json"]
    assert kept.read_text() == "mine"


def test_publishing_needs_a_run_folder(tmp_path):
    done = subprocess.run(["bash", str(ROOT / "scripts/publish_records.sh"), "missing"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "usage" in done.stderr
