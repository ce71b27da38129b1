"""The record fields beyond the scores (label, curves, clustering): reading them strictly, leaving the
optional ones out when empty, validating them, and the tables, curve tables and plots built from them."""

import json

import pytest

from leaderboard.curves import build_curves, markdown_curve_table, svg_plot
from leaderboard.page import markdown_table, write_report
from leaderboard.records import RecordError, ResultRecord
from leaderboard.tables import build_clustering_tables, build_tables
from leaderboard.validate import validate
from tests.leaderboard.factory import KNOWN, METRIC_INFO, PINNED, make_record

CLUSTER_INFO = {"cluster_ari": {"higher_is_better": True, "label": "ARI"},
                "davies_bouldin": {"higher_is_better": False, "label": "DBI"}}


def curve(ic, cc=None, x=(1, 2, 3)):
    splits = {"test_ic": list(ic)} | ({"test_cc": list(cc)} if cc is not None else {})
    return {"context_size": {"metric": "psnr", "x": list(x), "splits": splits}}


def with_analyses(label="cnp (max) + DA", seed=0, ic=(10.0, 20.0, 30.0), ari=0.5, dbi=1.0, **kw):
    return make_record("cnp", seed=seed, label=label, curves=curve(ic, [v + 1 for v in ic]),
                       clustering={"splits": ["test_ic", "test_cc"], "tasks": 30, "categories": 3,
                                   "scores": {"cluster_ari": ari, "davies_bouldin": dbi}},
                       metric_info={**METRIC_INFO, **CLUSTER_INFO}, **kw)


def test_optional_fields_round_trip_and_are_left_out_when_empty():
    record = with_analyses()
    assert ResultRecord.from_json(record.to_json()) == record
    plain = json.loads(make_record().to_json())
    assert "label" in plain and not {"curves", "clustering", "per_category", "eval_dataset"} & set(plain)
    assert ResultRecord.from_json(json.dumps(plain)).curves == {}


def _edit(change):
    data = json.loads(with_analyses().to_json())
    change(data)
    return json.dumps(data)


@pytest.mark.parametrize("change, reason", [
    (lambda d: d.update(label=""), "field 'label': must not be empty"),
    (lambda d: d["curves"]["context_size"].update(x=[1, 1, 2]), "must be a non-empty, increasing list"),
    (lambda d: d["curves"]["context_size"].update(x=[1, 2.5, 3]), "expected an integer, got a number"),
    (lambda d: d["curves"]["context_size"]["splits"].update(test_ic=[1.0]), "1 values for 3 points of x"),
    (lambda d: d["curves"]["context_size"]["splits"].update(test=[1.0, 2.0, 3.0]), "unknown split 'test'"),
    (lambda d: d["curves"]["context_size"].update(metric="ssim"), "metric 'ssim' not in metric_info"),
    (lambda d: d["curves"]["context_size"].pop("x"), "expected exactly the keys metric, splits, x"),
    (lambda d: d["clustering"]["scores"].update(silhouette=0.3), "silhouette not in metric_info"),
    (lambda d: d["clustering"].update(tasks=-1), "field 'clustering.tasks': must not be negative"),
    (lambda d: d["clustering"].update(splits=["train"]), "unknown split 'train'"),
])
def test_bad_optional_fields_are_rejected_with_a_one_line_reason(change, reason):
    with pytest.raises(RecordError) as info:
        ResultRecord.from_json(_edit(change))
    assert reason in str(info.value) and "\n" not in str(info.value)


def test_validation_rejects_non_finite_curves_and_scores_and_keeps_variants_of_one_seed_apart():
    records = [("a.json", with_analyses()), ("b.json", with_analyses(label="cnp (max)")),
               ("c.json", with_analyses(label="cnp (max)")),
               ("d.json", with_analyses(label="cnp (mean)", ic=(1.0, float("nan"), 2.0))),
               ("e.json", with_analyses(label="cnp (CA)", ari=float("inf")))]
    accepted, rejected = validate(records, KNOWN, PINNED)
    assert [r.label for r in accepted] == ["cnp (max) + DA", "cnp (max)"]  # same method and seed, two rows
    assert [(p, reason.split(" (")[0]) for p, reason in rejected] == [
        ("c.json", "duplicate seed 0 for cnp"),
        ("d.json", "non-finite metric curves.context_size.test_cc[1] = nan"),
        ("e.json", "non-finite metric clustering.scores.cluster_ari = inf")]


def test_rows_are_named_by_label_and_clustering_has_its_own_table():
    records = [with_analyses(seed=s, ari=0.2 + 0.1 * s) for s in range(2)] + [
        with_analyses(label="cnp (max, FCL) + DA", ari=0.9, dbi=0.5), make_record()]
    table = build_tables(records)[0]
    assert [row.name for row in table.rows] == ["cnp (max) + DA", "cnp (max, FCL) + DA", "context-mean"]
    clusters = build_clustering_tables(records)
    # by the first score (ARI), best first; no bold: FCL has one seed, so no spread to beat
    assert [[r.name for r in t.rows] for t in clusters] == [["cnp (max, FCL) + DA", "cnp (max) + DA"]]
    text = markdown_table(clusters[0]).splitlines()
    assert text[0] == "| Method | n | ARI ↑ | DBI ↓ |"
    assert text[2] == "| cnp (max, FCL) + DA | 1 | 0.90 | 0.50 |"
    assert text[3] == "| cnp (max) + DA | 2 | 0.25 ± 0.07 | 1.00 ± 0.00 |"


def test_curves_average_seeds_per_point_and_render_as_a_table_and_a_plot():
    records = [with_analyses(seed=0, ic=(10.0, 20.0, 30.0)), with_analyses(seed=1, ic=(12.0, 22.0, 32.0)),
               make_record("maml", label="maml (head)", curves=curve((5.0, 6.0), x=(1, 2)))]
    [cs] = build_curves(records)
    assert cs.x == (1, 2, 3) and cs.title == "PSNR (dB) against context size K"
    assert [(line.name, line.n) for line in cs.lines] == [
        ("cnp (max) + DA · IC", 2), ("cnp (max) + DA · CC", 2), ("maml (head) · IC", 1)]
    assert cs.lines[0].values == (11.0, 21.0, 31.0) and cs.lines[2].values == (5.0, 6.0, None)
    rows = markdown_curve_table(cs).splitlines()
    assert rows[0] == ("| context size K | cnp (max) + DA · IC (n=2) | cnp (max) + DA · CC (n=2) "
                       "| maml (head) · IC (n=1) |")
    assert rows[4] == "| 3 | 31.00 | 32.00 | — |"
    svg = svg_plot(cs)
    assert svg.count("<polyline") == 3 and svg.count('stroke-dasharray="6 4"') == 2  # CC dashed, + legend
    assert svg == svg_plot(cs)  # deterministic


def test_report_writes_a_plot_per_curve_set_and_links_it(tmp_path):
    written = write_report([with_analyses(), make_record()], tmp_path)
    assert str(tmp_path / "distractor-tiny-context-size.svg") in written
    readme = (tmp_path / "README.md").read_text()
    assert "![PSNR (dB) against context size K](distractor-tiny-context-size.svg)" in readme
    assert "### Task representations by category" in readme
    page = (tmp_path / "index.html").read_text()
    assert '<img src="distractor-tiny-context-size.svg"' in page and "task representations" in page


def test_the_validation_curve_is_plotted_against_the_training_step(tmp_path):
    def run(seed, values, x):
        return make_record("cnp", seed=seed, label="cnp (max)", curves={
            "validation": {"metric": "psnr", "x": list(x), "splits": {"val_ic": list(values)}}})

    records = [run(0, (30.0, 20.0), (50, 100)), run(1, (34.0, 26.0, 22.0), (50, 100, 150))]
    [cs] = build_curves(records)
    assert cs.title == "PSNR (dB) against training step" and cs.x == (50, 100, 150)
    [line] = cs.lines
    assert line.name == "cnp (max) · val IC" and line.values == (32.0, 23.0, 22.0) and line.n == 2
    written = write_report(records, tmp_path)
    assert str(tmp_path / "distractor-tiny-validation.svg") in written
    readme = (tmp_path / "README.md").read_text()
    assert "![PSNR (dB) against training step](distractor-tiny-validation.svg)" in readme
    assert "at each validation during training" in readme and "context samples" not in readme
