"""The report: files written, CSV parse-back, escaping, byte-for-byte determinism, atomic writes."""

import csv
import html.parser
import io
import os
import re

import pytest

import leaderboard.files
from leaderboard.page import write_report
from leaderboard.tables import CSV_FIELDS
from tests.leaderboard.factory import FINGERPRINT, make_record
from tests.leaderboard.test_tables import ONE_SEED, THREE_SEEDS

RECORDS = THREE_SEEDS + ONE_SEED + [make_record(preset="small", seed=s, ic=70.0 + s) for s in range(2)]


def test_writes_readme_a_csv_per_table_and_index_html(tmp_path):
    written = write_report(RECORDS, tmp_path / "out")
    names = ["README.md", "distractor-small.csv", "distractor-tiny.csv", "index.html"]
    assert written == [str(tmp_path / "out" / n) for n in names]
    assert sorted(os.listdir(tmp_path / "out")) == sorted(names)  # nothing else, no temporary files


def test_readme_headings_tables_and_footers(tmp_path):
    write_report(RECORDS, tmp_path)
    readme = (tmp_path / "README.md").read_text()
    assert readme.index("## distractor · small") < readme.index("## distractor · tiny")
    assert f"fingerprint `{FINGERPRINT[:12]}` · recipe distractor v2 · headline PSNR (dB)" in readme
    assert "[CSV](distractor-tiny.csv)" in readme
    assert ("| context-mean (floor) | 3 | 53 ± 4 | 12 ± 2 | 42 ± 3 | 24 ± 4 | — | self-reported | f9bb232 | "
            f"`{FINGERPRINT[:12]}` | — |" in readme)
    assert "[distractor · tiny](#distractor--tiny)" in readme  # the navigation
    assert "4 records from 2 methods; seeds 0, 1, 2." in readme
    assert "2 records from 1 method; seeds 0, 1." in readme
    assert readme.endswith("6 records in 2 tables.\n")


def test_csv_parses_back_to_the_raw_means_stds_and_n(tmp_path):
    write_report(RECORDS, tmp_path)
    rows = list(csv.DictReader(io.StringIO((tmp_path / "distractor-tiny.csv").read_text())))
    assert tuple(rows[0]) == CSV_FIELDS
    assert len(rows) == 8  # 2 methods x 4 columns
    cell = next(r for r in rows if r["method"] == "context-mean" and r["split"] == "test_cc"
                and r["metric"] == "psnr")
    assert float(cell["mean"]) == 42.0 and float(cell["std"]) == 7 ** 0.5 and int(cell["n"]) == 3
    assert cell["fingerprint"] == FINGERPRINT and cell["higher_is_better"] == "true"
    assert cell["label"] == "PSNR (dB)" and cell["method_version"] == "1"
    err = next(r for r in rows
               if r["method"] == "cnp" and r["split"] == "test_ic" and r["metric"] == "rot_err_deg")
    assert (float(err["mean"]), err["std"], err["n"]) == (15.0, "", "1")  # one seed: no spread
    assert err["higher_is_better"] == "false"


class _Text(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.text = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)

    def handle_data(self, data):
        self.text.append(data)


def test_every_string_is_escaped_in_html_and_markdown(tmp_path):
    evil = "<script>alert('x')</script>"
    info = {"psnr": {"higher_is_better": True, "label": "<b>ADD</b> & co"},
            "rot_err_deg": {"higher_is_better": False, "label": "rot"}}
    records = [make_record(evil, metric_info=info, variant='"><img src=x>'), make_record(metric_info=info)]
    write_report(records, tmp_path)
    page = (tmp_path / "index.html").read_text()
    assert page.count("<script>") == 1  # the page's own sorting script, nothing from a record
    assert evil not in page and "<b>ADD" not in page and "<img" not in page
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt;" in page
    assert "&lt;b&gt;ADD&lt;/b&gt; &amp; co" in page
    parser = _Text()
    parser.feed(page)
    assert parser.tags.count("script") == 1 and not {"b", "img"} & set(parser.tags)
    assert evil in "".join(parser.text)  # shown as text, exactly
    readme = (tmp_path / "README.md").read_text()
    prose = re.sub(r"(`+) .*? \1|`[^`]*`", "", readme)  # code spans show their text as it is
    assert re.search(r"(?<!\\)<", prose) is None  # every other < is escaped: no HTML tag reaches a renderer
    assert r"\<script>alert('x')\</script>" in readme
    rows = list(csv.DictReader(io.StringIO((tmp_path / "distractor-tiny.csv").read_text())))
    assert evil in {r["method"] for r in rows}  # the CSV is data: the raw name


def test_same_records_give_the_same_bytes_in_any_order(tmp_path):
    write_report(RECORDS, tmp_path / "a")
    write_report(list(reversed(RECORDS)), tmp_path / "b")
    for name in os.listdir(tmp_path / "a"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    other = [make_record(seed=s, ic=1.0) for s in range(2)]
    write_report(other, tmp_path / "c")
    assert (tmp_path / "c" / "README.md").read_bytes() != (tmp_path / "a" / "README.md").read_bytes()


def test_a_crash_while_writing_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    (tmp_path / "README.md").write_text("old tables\n")

    def crash(src, dst):
        raise OSError("disk gone")

    monkeypatch.setattr(leaderboard.files.os, "replace", crash)
    with pytest.raises(OSError, match="disk gone"):
        write_report(RECORDS, tmp_path)
    assert os.listdir(tmp_path) == ["README.md"]
    assert (tmp_path / "README.md").read_text() == "old tables\n"


def test_no_records_still_gives_a_page(tmp_path):
    write_report([], tmp_path)
    assert "No records yet." in (tmp_path / "README.md").read_text()
    assert "No records yet." in (tmp_path / "index.html").read_text()


def test_names_unfit_for_a_file_name_write_nothing(tmp_path):
    with pytest.raises(ValueError, match="cannot be part of a file name"):
        write_report([make_record(dataset="../x")], tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_table_tested_on_another_dataset_is_written_under_a_safe_name(tmp_path):
    other = {"dataset": "other", "fingerprint": "e" * 64}
    records = [make_record("cnp"), make_record("cnp", eval_dataset=other)]
    written = write_report(records, tmp_path)
    assert sorted(os.path.basename(p) for p in written) == [
        "README.md", "distractor-on-other-tiny.csv", "distractor-tiny.csv", "index.html"]
    readme = (tmp_path / "README.md").read_text()
    assert "## distractor->other · tiny" in readme and "(distractor-on-other-tiny.csv)" in readme
    assert "--eval-dataset other" in readme
    assert "test fingerprint `eeeeeeeeeeee`" in readme and readme.count("test fingerprint") == 1


def test_a_table_scored_on_several_draws_says_how_many(tmp_path):
    draws = {"lr": 0.001, "eval_draws": 10}
    write_report([make_record(config=draws), make_record(preset="small")], tmp_path)
    readme = (tmp_path / "README.md").read_text()
    assert "headline PSNR (dB) · test draws per task 10 · [CSV](distractor-tiny.csv)" in readme
    assert readme.count("test draws per task") == 1  # the one-draw table says nothing
    assert "test draws per task 10" in (tmp_path / "index.html").read_text()


def test_rows_link_their_records_and_give_the_command_that_makes_them(tmp_path):
    records = [make_record("cnp", seed=s, label="cnp (max) + DA", ic=60.0 + s) for s in range(2)]
    links = [f"results/cnp,aggregator=max+da--distractor-tiny--seed-{s}.json" for s in range(2)]
    write_report(records + [make_record()], tmp_path, [*links, None])
    readme = (tmp_path / "README.md").read_text()
    assert f"[0]({links[0]}) [1]({links[1]})" in readme
    command = ("mvbench run --method cnp --dataset distractor --preset tiny --seeds 0,1 "
               "--hparam aggregator=max --da")
    assert f"- cnp (max) + DA: `{command}`" in readme
    assert "context-mean (floor): `mvbench run --method context-mean" in readme  # no file: no variant
    page = (tmp_path / "index.html").read_text()
    assert f'<a href="{links[1]}">seed 1</a>' in page and f"<code>{command}</code>" in page


def test_a_row_with_a_thesis_number_shows_it_with_its_source(tmp_path):
    records = [make_record("cnp", seed=s, label="cnp (max) + DA") for s in range(2)]
    write_report(records, tmp_path)
    readme = (tmp_path / "README.md").read_text()
    assert "| 2.45 / 3.75 | self-reported |" in readme  # Table 3.1, DA, Max
    assert "Thesis: cnp (max) + DA: Table 3.1, DA, Max; pixel error." in readme


def test_submissions_are_marked_re_scored(tmp_path):
    submitted = {"file": "p.jsonl", "format": "mvsuite-predictions-jsonl", "sha256": "a" * 64}
    write_report([make_record("mine", submission=submitted), make_record()], tmp_path)
    readme = (tmp_path / "README.md").read_text()
    assert "| mine | 1 |" in readme and "| re-scored |" in readme and "| self-reported |" in readme
    command = "mvbench submit p.jsonl --dataset distractor --preset tiny --method mine --label mine --seed 0"
    assert f"`{command}`" in readme
