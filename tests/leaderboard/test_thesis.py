"""The chapter map of ``leaderboard/thesis.json``: every benchmark dataset under one chapter, by
dataset (chapters 4 and 5 share the MCMS recipe), each chapter's write-up page present."""

from pathlib import Path

from benchmarks.registry import DATASETS
from leaderboard.page import write_report
from leaderboard.thesis import chapter_of, chapters
from tests.leaderboard.factory import make_record

LEADERBOARD = Path(__file__).resolve().parents[2] / "leaderboard"


def test_every_benchmark_dataset_has_exactly_one_chapter_and_every_page_exists():
    listed = [d for c in chapters() for d in c.datasets]
    registered = [n for n in DATASETS.names() if n != "toy"]  # the suite's own fixture (tests/conftest.py)
    assert sorted(listed) == sorted(registered)
    for chapter in chapters():
        assert (LEADERBOARD / chapter.page).is_file(), chapter.page


def test_tables_of_one_recipe_go_to_the_chapter_of_their_dataset():
    assert chapter_of("mcms-occlusion").chapter == 4
    assert chapter_of("fewshot-occlusion").chapter == 5
    assert chapter_of("mcms-pbr->mcms-occlusion").chapter == 4  # a train->test table: its training set
    assert chapter_of("letters-homogeneous->letters").chapter == 7
    assert chapter_of("not-a-benchmark") is None


def test_the_report_files_a_few_shot_table_under_chapter_5_not_4(tmp_path):
    records = [make_record(dataset=d, recipe="mcms", recipe_version="3.0.0")
               for d in ("mcms-pbr", "fewshot-pbr")]
    write_report(records, tmp_path)
    readme = (tmp_path / "README.md").read_text()
    nav = readme[:readme.index("## mcms-pbr")]
    ch4, ch5 = nav.index("Chapter 4"), nav.index("Chapter 5")
    assert ch4 < nav.index("[mcms-pbr · tiny]") < ch5 < nav.index("[fewshot-pbr · tiny]")
