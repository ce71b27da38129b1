"""The published records still read, and the committed tables are what they give."""

import csv
import json
from pathlib import Path

from leaderboard.page import write_report
from leaderboard.records import ResultRecord, load_records
from tests.conftest import ROOT

BOARD = ROOT / "leaderboard"


def _published() -> list[tuple[str, ResultRecord]]:
    loaded = load_records(sorted((BOARD / "results").glob("*.json")))
    assert loaded
    assert [(path, str(item)) for path, item in loaded if not isinstance(item, ResultRecord)] == []
    return loaded


def test_published_records_read_and_write_back_the_same_bytes():
    for path, record in _published():
        assert record.to_json() == Path(path).read_text(), path


def test_the_committed_tables_are_what_the_published_records_give(tmp_path):
    published = _published()
    links = [f"results/{Path(path).name}" for path, _ in published]  # as `mvbench report --out leaderboard`
    for path in write_report([record for _, record in published], tmp_path, links):
        name = Path(path).name
        assert Path(path).read_bytes() == (BOARD / name).read_bytes(), name


def test_mvbench_report_rejects_impossible_and_incomplete_copies_of_a_published_record(tmp_path, capsys):
    from benchmarks.cli import main

    published = BOARD / "results" / "cnp,aggregator=max+da--distractor-small--seed-0.json"
    good = json.loads(published.read_text())

    def variant(name, change):
        data = json.loads(json.dumps(good))
        change(data)
        (tmp_path / name).write_text(json.dumps(data))
        return str(tmp_path / name)

    files = [variant("good.json", lambda d: None),
             variant("negative.json", lambda d: d["metrics"]["test_ic"].update(pixel_err=-17.6)),
             variant("no-cc.json", lambda d: d["metrics"].pop("test_cc")),
             variant("flipped.json", lambda d: d["metric_info"]["pixel_err"].update(higher_is_better=True)),
             variant("formula.json", lambda d: d.update(label='=HYPERLINK("http://x")'))]
    assert main(["report", *files, "--out", str(tmp_path / "board")]) == 0
    captured = capsys.readouterr()
    assert captured.err.splitlines() == [
        f"rejected {files[1]}: impossible metric test_ic.pixel_err = -17.6: pixel_err is >= 0",
        f"rejected {files[2]}: missing split test_cc, which the distractor/small table shows "
        f"(from {files[0]})",
        f"rejected {files[3]}: metric_info says pixel_err is higher-is-better, but it is declared "
        "lower-is-better"]
    assert captured.out.startswith("2 records accepted, 3 rejected")
    rows = list(csv.DictReader((tmp_path / "board" / "distractor-small.csv").open()))
    assert {r["row"] for r in rows} == {"cnp (max) + DA", "'=HYPERLINK(\"http://x\")"}
