"""The published records still read, and the committed tables are what they give."""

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
    for path in write_report([record for _, record in _published()], tmp_path):
        name = Path(path).name
        assert Path(path).read_bytes() == (BOARD / name).read_bytes(), name
