"""Tables: columns, mean ± std by hand, bold on the best row either way, formatting, order."""

import csv
import io
import math
import random

import pytest

from leaderboard.page import markdown_table
from leaderboard.tables import (
    MISSING,
    build_tables,
    csv_text,
    fixed,
    markdown_escape,
    spreadsheet_text,
)
from tests.leaderboard.factory import OTHER_FINGERPRINT, make_record

# context-mean, three seeds: IC psnr 50, 52, 57 -> mean 53, deviations -3, -1, 4, sample variance 26/2 = 13
# CC psnr 40, 41, 45 -> mean 42, variance (4 + 1 + 9)/2 = 7; rot_err_deg 10, 12, 14 -> 12 ± 2, CC (x2) 24 ± 4
THREE_SEEDS = [
    make_record(seed=s, ic=ic, cc=cc, err=err)
    for s, ic, cc, err in [(0, 50.0, 40.0, 10.0), (1, 52.0, 41.0, 12.0), (2, 57.0, 45.0, 14.0)]
]
# cnp, one seed: better on IC psnr (higher is better), worse on rot_err_deg (lower is better) and on CC psnr
ONE_SEED = [make_record("cnp", seed=0, ic=60.0, cc=30.0, err=15.0)]


def table_of(records):
    tables = build_tables(records)
    assert len(tables) == 1
    return tables[0]


def test_columns_are_ic_then_cc_headline_first():
    table = table_of(THREE_SEEDS + ONE_SEED)
    assert [(c.split, c.metric) for c in table.columns] == [
        ("test_ic", "psnr"),
        ("test_ic", "rot_err_deg"),
        ("test_cc", "psnr"),
        ("test_cc", "rot_err_deg"),
    ]
    assert [c.heading for c in table.columns] == [
        "IC PSNR (dB) ↑",
        "IC rot. err (°) ↓",
        "CC PSNR (dB) ↑",
        "CC rot. err (°) ↓",
    ]
    assert (table.dataset, table.preset, table.headline) == ("distractor", "tiny", "psnr")


def test_the_headline_comes_first_even_when_it_sorts_last():
    table = table_of([make_record(headline="rot_err_deg")])
    assert [c.metric for c in table.columns] == ["rot_err_deg", "psnr", "rot_err_deg", "psnr"]


def test_mean_and_sample_std_over_three_seeds():
    table = table_of(THREE_SEEDS + ONE_SEED)
    cm = [row.method for row in table.rows].index("context-mean")
    row = table.rows[cm]
    assert row.n == 3 and row.seeds == (0, 1, 2)
    assert [c.mean for c in row.cells] == [53.0, 12.0, 42.0, 24.0]
    assert [c.std for c in row.cells] == pytest.approx([13**0.5, 2.0, 7**0.5, 4.0])
    # one significant digit of each column's smallest spread (the other row has one seed: none)
    assert [table.cell_text(cm, j) for j in range(4)] == ["53 ± 4", "12 ± 2", "42 ± 3", "24 ± 4"]


def test_a_single_seed_shows_the_mean_alone_and_no_std():
    table = table_of(ONE_SEED)
    assert table.rows[0].n == 1 and math.isnan(table.rows[0].cells[0].std)
    assert table.cell_text(0, 0) == "60.00"
    rows = list(csv.DictReader(io.StringIO(csv_text(table))))
    assert rows[0]["n"] == "1" and rows[0]["std"] == "" and float(rows[0]["mean"]) == 60.0


def _seeds(method, ics, errs=None, **kw):
    errs = errs or [10.0] * len(ics)
    return [make_record(method, seed=s, ic=ic, err=e, label=method, **kw)
            for s, (ic, e) in enumerate(zip(ics, errs, strict=True))]


def test_best_mean_is_bold_only_when_it_beats_the_next_by_more_than_the_spread():
    # IC psnr (higher is better): a 60 ± 1, b 55 ± 1, c 50 ± 1: a beats b by 5 > 1
    # rot_err_deg (lower is better): a 10 ± 1, b 10.5 ± 0.5, c 20: a beats b by 0.5, not more than 1
    records = (_seeds("cnp", [59.0, 60.0, 61.0], [9.0, 10.0, 11.0]) + _seeds("maml", [54.0, 55.0, 56.0],
               [10.0, 10.5, 11.0]) + _seeds("context-mean", [49.0, 50.0, 51.0], [20.0, 20.0, 20.0]))
    table = table_of(records)
    methods = [row.method for row in table.rows]
    assert methods == ["cnp", "maml", "context-mean"]  # by IC psnr, best first
    assert table.best(0) == {0} and table.best(1) == frozenset()
    lines = markdown_table(table).splitlines()
    # decimals: IC psnr's smallest spread is 1 (0 decimals), rot_err_deg's 0.5 (1); CC psnr has none
    assert lines[2] == "| cnp | 3 | **60 ± 1** | 10.0 ± 1.0 | 40.00 ± 0.00 | 20 ± 2 |"
    assert lines[4].startswith("| context-mean (floor) | 3 | 50 ± 1 |")


def test_the_lower_is_better_headline_sorts_ascending_and_a_floor_row_sorts_with_the_others():
    records = (_seeds("cnp", [1.0, 2.0], [5.0, 6.0], headline="rot_err_deg")
               + _seeds("context-mean", [1.0, 2.0], [3.0, 3.5], headline="rot_err_deg")
               + _seeds("maml", [1.0, 2.0], [9.0, 8.0], headline="rot_err_deg"))
    table = table_of(records)
    assert [(r.method, r.floor) for r in table.rows] == [("context-mean", True), ("cnp", False),
                                                         ("maml", False)]


def test_one_seed_or_one_row_is_never_bold():
    assert table_of(THREE_SEEDS + ONE_SEED).best(0) == frozenset()  # cnp has one seed
    assert table_of(THREE_SEEDS).best(0) == frozenset()


def test_a_resubmitted_run_is_a_row_of_its_own():
    submitted = {"file": "p.jsonl", "format": "mvsuite-predictions-jsonl", "sha256": "a" * 64}
    table = table_of(_seeds("cnp", [1.0, 2.0]) + _seeds("cnp", [3.0, 4.0], submission=submitted))
    assert [(r.name, r.submitted) for r in table.rows] == [("cnp", True), ("cnp", False)]
    rows = list(csv.DictReader(io.StringIO(csv_text(table))))
    assert {r["scoring"] for r in rows} == {"re-scored", "self-reported"}


def test_header_and_alignment_rows():
    lines = markdown_table(table_of(ONE_SEED)).splitlines()  # an extra table's: no provenance columns
    assert lines[0] == (
        "| Method | n | IC PSNR (dB) ↑ | IC rot. err (°) ↓ | CC PSNR (dB) ↑ | CC rot. err (°) ↓ |"
    )
    assert lines[1] == "| :--- | ---: | ---: | ---: | ---: | ---: |"


@pytest.mark.parametrize(
    "means, expected",
    [
        ([0.8534, 0.1], ["0.853", "0.100"]),  # three significant digits of the largest mean
        ([0.01234], ["0.0123"]),
        ([85.234, 3.0], ["85.23", "3.00"]),  # at least two decimals
        ([1234.5], ["1234.50"]),
        ([0.0], ["0.00"]),
        ([0.001, -0.0001], ["0.00100", "-0.00010"]),  # the largest magnitude sets the decimals
    ],
)
def test_without_spread_numbers_in_a_column_share_three_significant_digits(means, expected):
    records = [make_record(f"m{i}", ic=m) for i, m in enumerate(means)]
    table = table_of(records)
    assert [table.cell_text(i, 0).split(" ± ")[0] for i in range(len(means))] == expected


@pytest.mark.parametrize(
    "spread, expected",
    [
        ([31.0, 31.5, 32.0], "31.5 ± 0.5"),  # std 0.5: one decimal
        ([31.4, 31.5, 31.6], "31.5 ± 0.1"),
        ([20.0, 30.0, 40.0], "30 ± 10"),
        ([0.1, 0.1, 0.1], "0.10 ± 0.00"),  # no spread: three significant digits of the largest mean
    ],
)
def test_the_spread_sets_the_decimals_of_a_column(spread, expected):
    table = table_of(_seeds("cnp", spread) + _seeds("maml", [1.0, 1.0, 1.0]))
    assert table.cell_text([r.method for r in table.rows].index("cnp"), 0) == expected


def test_fixed_never_prints_negative_zero():
    assert fixed(-0.0001, 2) == "0.00" and fixed(-0.01, 2) == "-0.01"


def test_a_metric_only_some_records_report_is_left_out_and_a_missing_split_is_a_dash():
    extra = make_record(
        "maml",
        metrics={"test_ic": {"psnr": 1.0, "rot_err_deg": 2.0, "ssim": 0.3}},
        metric_info={**make_record().metric_info, "ssim": {"higher_is_better": True, "label": "SSIM"}},
    )
    table = table_of(THREE_SEEDS + [extra])
    assert "ssim" not in {c.metric for c in table.columns}
    maml = [row.method for row in table.rows].index("maml")
    # decimals from context-mean's spread (IC psnr's std 3.6: none)
    assert [table.cell_text(maml, j) for j in range(4)] == ["1", "2", MISSING, MISSING]


def test_a_cell_with_fewer_seeds_than_its_row_says_so():
    partial = make_record(seed=3, metrics={"test_ic": {"psnr": 53.0, "rot_err_deg": 12.0}})
    table = table_of(THREE_SEEDS + [partial])
    assert table.rows[0].n == 4
    assert table.cell_text(0, 0) == "53 ± 3"  # 50, 52, 57, 53: variance 26/3, std 2.94
    assert table.cell_text(0, 2) == "42 ± 3 (n=3)"


def test_tables_sorted_by_dataset_and_preset_rows_by_method_whatever_the_input_order():
    records = THREE_SEEDS + ONE_SEED + [make_record(dataset="alpha"), make_record(preset="small", seed=5)]
    shuffled = records[:]
    random.Random(0).shuffle(shuffled)
    tables = build_tables(shuffled)
    assert [(t.dataset, t.preset) for t in tables] == [
        ("alpha", "tiny"),
        ("distractor", "small"),
        ("distractor", "tiny"),
    ]
    assert tables == build_tables(records) == build_tables(reversed(records))


def test_records_of_one_table_must_cite_one_fingerprint():
    with pytest.raises(ValueError, match="differ in fingerprint"):
        build_tables([make_record(), make_record("cnp", fingerprint=OTHER_FINGERPRINT)])


def test_markdown_escape_keeps_cells_inert():
    assert markdown_escape("a|b <i>x</i> *y* _z_ `c`") == r"a\|b \<i>x\</i> \*y\* \_z\_ \`c\`"
    assert markdown_escape("two\nlines") == "two lines"
    # plain where Markdown reads it as itself: an arrow, an ampersand before a space
    assert markdown_escape("mcms-pbr->mcms-occlusion & co") == "mcms-pbr->mcms-occlusion & co"
    assert markdown_escape("&amp; [x](y) ~~s~~") == r"\&amp; \[x\](y) \~\~s\~\~"


def test_per_category_tables_hold_the_headline_per_category_and_split():
    from leaderboard.tables import build_category_tables

    def per_category(car, bus):
        return {
            "test_ic": {"car": {"psnr": car, "rot_err_deg": 1.0}},
            "test_cc": {"bus": {"psnr": bus, "rot_err_deg": 2.0}},
        }

    records = [make_record("cnp", seed=s, per_category=per_category(10.0 + s, 5.0)) for s in (0, 1)]
    records.append(make_record("maml", per_category=per_category(30.0, 1.0)))
    [table] = build_category_tables([*records, make_record("context-mean")])  # no per_category: no row
    assert [c.heading for c in table.columns] == ["IC car ↑", "CC bus ↑"]
    assert [r.method for r in table.rows] == ["maml", "cnp"]  # by the first category, best first
    assert table.rows[1].cells[0].mean == 10.5 and table.rows[1].cells[0].n == 2
    assert table.best(0) == table.best(1) == frozenset()  # maml has one seed: no spread to beat


def test_records_tested_on_another_dataset_get_their_own_table():
    records = [
        make_record("cnp"),
        make_record("cnp", eval_dataset={"dataset": "other", "fingerprint": "e" * 64}),
    ]
    assert sorted(t.dataset for t in build_tables(records)) == ["distractor", "distractor->other"]


def _csv_rows(records):
    return list(csv.DictReader(io.StringIO(csv_text(table_of(records)))))


def test_csv_text_cells_that_would_be_formulas_come_out_as_text():
    info = {"psnr": {"higher_is_better": True, "label": "@SUM(1)"},
            "rot_err_deg": {"higher_is_better": False, "label": "rot. err (°)"}}
    rows = _csv_rows([make_record("cnp", label='=HYPERLINK("http://x")', metric_info=info),
                      make_record("maml", label="+1", metric_info=info),
                      make_record("context-mean", label=" -2+3", metric_info=info),
                      make_record("cnp", seed=1, label="\t=1", method_version="=1", metric_info=info)])
    assert {r["row"] for r in rows} == {"'=HYPERLINK(\"http://x\")", "'+1", "' -2+3", "'\t=1"}
    assert {r["label"] for r in rows if r["metric"] == "psnr"} == {"'@SUM(1)"}
    assert {r["method_version"] for r in rows} == {"1", "'=1"}
    assert {r["label"] for r in rows if r["metric"] == "rot_err_deg"} == {"rot. err (°)"}  # left as it is


def test_csv_numbers_stay_numbers_even_when_negative():
    info = {"silhouette": {"higher_is_better": True, "label": "SS"}}
    scores = [make_record(seed=s, metrics={"test_ic": {"silhouette": v}}, headline="silhouette",
                          metric_info=info) for s, v in ((0, -0.25), (1, -0.75))]
    [row] = _csv_rows(scores)
    assert ",true,-0.5," in csv_text(table_of(scores))  # unquoted: a spreadsheet reads a number
    assert (row["mean"], row["n"]) == ("-0.5", "2") and float(row["std"]) == pytest.approx(0.125**0.5)


@pytest.mark.parametrize("text, cell", [
    ("=1+1", "'=1+1"), ("+1", "'+1"), ("-1", "'-1"), ("@A1", "'@A1"), ("\tx", "'\tx"), ("\rx", "'\rx"),
    ("  =1", "'  =1"), ("cnp (max) + DA", "cnp (max) + DA"), ("a=b", "a=b"), ("", ""),
])
def test_spreadsheet_text(text, cell):
    assert spreadsheet_text(text) == cell
