"""Validation: each reason a record is kept out of the tables, one reason per record."""

import pytest

from leaderboard.records import RecordError
from leaderboard.validate import validate
from tests.leaderboard.factory import FINGERPRINT, KNOWN, OTHER_FINGERPRINT, PINNED, make_record


def judge(*items):
    return validate([(f"r{i}.json", item) for i, item in enumerate(items)], KNOWN, PINNED)


def test_good_records_are_accepted_in_order():
    records = [make_record(seed=s) for s in (2, 0, 1)] + [make_record("cnp")]
    accepted, rejected = judge(*records)
    assert accepted == records and rejected == []


def _metrics(**splits):
    return {"val_ic": {"psnr": 1.0}, **splits}


@pytest.mark.parametrize("bad, reason", [
    (RecordError("missing field: seed"), "bad record: missing field: seed"),
    (OSError(13, "Permission denied"), "unreadable: PermissionError: [Errno 13] Permission denied"),
    (make_record("mystery"), "unknown method 'mystery'"),
    (make_record(dataset="mcms"), "unknown dataset/preset mcms/tiny (no pinned fingerprint)"),
    (make_record(preset="paper"), "unknown dataset/preset distractor/paper (no pinned fingerprint)"),
    (make_record(fingerprint=OTHER_FINGERPRINT),
     "fingerprint ffffffffffff… differs from the pinned 0123456789ab… for distractor/tiny"),
    (make_record(ic=float("nan")), "non-finite metric test_ic.psnr = nan"),
    (make_record(err=float("inf")), "non-finite metric test_cc.rot_err_deg = inf"),
    (make_record(metrics=_metrics(test_ic={"rot_err_deg": 1.0})),
     "missing metric: headline 'psnr' not in test_ic"),
    (make_record(metrics=_metrics(test_ic={"psnr": 1.0}, test_cc={})),
     "missing metric: headline 'psnr' not in test_cc"),
    (make_record(metrics=_metrics()), "missing metrics: no test split (test_ic or test_cc)"),
    (make_record(eval_dataset={"dataset": "mcms", "fingerprint": "e" * 64}),
     "unknown test dataset/preset mcms/tiny (no pinned fingerprint)"),
    (make_record(eval_dataset={"dataset": "distractor", "fingerprint": OTHER_FINGERPRINT}),
     "test fingerprint ffffffffffff… differs from the pinned 0123456789ab… for distractor/tiny"),
])
def test_each_reason(bad, reason):
    accepted, rejected = judge(make_record(), bad)
    assert accepted == [make_record()]
    assert rejected == [("r1.json", reason)]


def test_a_test_split_may_be_absent_if_the_other_has_the_headline():
    record = make_record(metrics=_metrics(test_ic={"psnr": 1.0}))
    assert judge(record) == ([record], [])


def test_duplicate_seed_rejects_the_later_record_and_names_the_first_file():
    first, other_method, again = make_record(seed=3), make_record("cnp", seed=3), make_record(seed=3, ic=99.0)
    accepted, rejected = judge(first, other_method, again)
    assert accepted == [first, other_method]
    reason = "duplicate seed 3 for context-mean on distractor/tiny (first in r0.json)"
    assert rejected == [("r2.json", reason)]


def test_a_rejected_record_does_not_count_as_the_first_of_a_seed():
    broken, good = make_record(ic=float("nan")), make_record()
    accepted, rejected = judge(broken, good)
    assert accepted == [good] and [p for p, _ in rejected] == ["r0.json"]


def test_a_table_keeps_one_headline_metric_description_and_method_version():
    info = {"psnr": {"higher_is_better": True, "label": "PSNR"},
            "rot_err_deg": {"higher_is_better": False, "label": "rot. err (°)"}}
    accepted, rejected = judge(
        make_record(),
        make_record("cnp", headline="rot_err_deg"),
        make_record("cnp", metric_info=info),
        make_record(seed=1, method_version="2"),
    )
    assert accepted == [make_record()]
    assert rejected == [
        ("r1.json", "headline 'rot_err_deg' differs from 'psnr' in r0.json for distractor/tiny"),
        ("r2.json", "metric_info for 'psnr' differs from r0.json for distractor/tiny"),
        ("r3.json", "method_version '2' differs from '1' in r0.json for context-mean on distractor/tiny"),
    ]


def test_a_table_keeps_one_number_of_evaluation_draws():
    older = make_record()  # no eval_draws in its config: one draw
    ten = make_record("cnp", config={"lr": 0.001, "eval_draws": 10})
    one = make_record("cnp", seed=1, config={"eval_draws": 1})
    assert judge(older, one) == ([older, one], [])
    reason = "scored on 10 evaluation draws, r0.json on 1, for distractor/tiny"
    assert judge(older, ten)[1] == [("r1.json", reason)]


def test_every_rejection_has_exactly_one_one_line_reason():
    items = [make_record("mystery", fingerprint=OTHER_FINGERPRINT, ic=float("nan")), RecordError("x")]
    _, rejected = judge(*items)
    assert len(rejected) == 2 and rejected[0][1] == "unknown method 'mystery'"
    assert all("\n" not in reason for _, reason in rejected)


def test_a_record_tested_on_a_pinned_dataset_is_accepted():
    tested = make_record("cnp", eval_dataset={"dataset": "distractor", "fingerprint": FINGERPRINT})
    assert judge(tested) == ([tested], [])


# --- what the metrics declare (leaderboard.metrics) and which splits a table shows -------------------

PIXELS = {"pixel_err": {"higher_is_better": False, "label": "pixel error"},
          "add_s_acc_0.1": {"higher_is_better": True, "label": "ADD-S-0.1d"}}


def pixel_record(method="context-mean", seed=0, ic=30.0, cc=32.0, acc=0.4, **overrides):
    """A distractor-like record: pixel error (>= 0, lower is better) and an accuracy (in [0, 1])."""
    fields = {"metrics": {split: {"pixel_err": err, "add_s_acc_0.1": acc}
                          for split, err in (("val_ic", ic), ("test_ic", ic), ("test_cc", cc))},
              "headline": "pixel_err", "metric_info": PIXELS}
    return make_record(method, seed, **(fields | overrides))


@pytest.mark.parametrize("bad, reason", [
    (pixel_record(ic=-3.0), "impossible metric test_ic.pixel_err = -3.0: pixel_err is >= 0"),
    (pixel_record(acc=1.5), "impossible metric test_cc.add_s_acc_0.1 = 1.5: add_s_acc_0.1 is in [0, 1]"),
    (pixel_record(metric_info={**PIXELS, "pixel_err": {"higher_is_better": True, "label": "pixel error"}}),
     "metric_info says pixel_err is higher-is-better, but it is declared lower-is-better"),
    (pixel_record(metrics={"test_ic": {"pixel_err": 1.0, "velocity_err": 0.5}},
                  metric_info={**PIXELS, "velocity_err": {"higher_is_better": False, "label": "v"}}),
     "undeclared metric 'velocity_err' (leaderboard/metrics.py gives no direction or range for it)"),
    (pixel_record(per_category={"test_ic": {"car": {"pixel_err": -1.0}}}),
     "impossible metric per_category.test_ic.car.pixel_err = -1.0: pixel_err is >= 0"),
    (pixel_record(curves={"context_size": {"metric": "add_s_acc_0.1", "x": [1, 2],
                                           "splits": {"test_ic": [0.5, 2.0]}}}),
     "impossible metric curves.context_size.test_ic[1] = 2.0: add_s_acc_0.1 is in [0, 1]"),
    (pixel_record(metric_info={**PIXELS, "silhouette": {"higher_is_better": True, "label": "SS"}},
                  clustering={"splits": ["test_ic"], "tasks": 6, "categories": 2,
                              "scores": {"silhouette": -1.5}}),
     "impossible metric clustering.scores.silhouette = -1.5: silhouette is in [-1, 1]"),
    (pixel_record(metrics={"val_ic": {"pixel_err": 1.0}, "test_ic": {"pixel_err": 30.0}}),
     "missing split test_cc, which the distractor/tiny table shows (from r0.json)"),
])
def test_each_reason_from_the_declarations(bad, reason):
    accepted, rejected = judge(pixel_record(), bad)
    assert accepted == [pixel_record()]
    assert rejected == [("r1.json", reason)]


def test_a_record_without_a_split_is_rejected_wherever_it_comes():
    incomplete = pixel_record("cnp", metrics={"test_ic": {"pixel_err": 30.0}})
    accepted, rejected = judge(incomplete, pixel_record(), pixel_record(seed=1))
    assert accepted == [pixel_record(), pixel_record(seed=1)]
    reason = "missing split test_cc, which the distractor/tiny table shows (from r1.json)"
    assert rejected == [("r0.json", reason)]


def test_a_table_whose_records_all_lack_a_split_shows_the_other_one():
    # Pascal1D has no test_cc: none of its records has one, and none is incomplete
    records = [pixel_record(seed=s, metrics={"test_ic": {"pixel_err": 30.0}}) for s in (0, 1)]
    assert judge(*records) == (records, [])


def test_a_rejected_record_still_shows_which_splits_the_data_has():
    diverged = pixel_record(cc=float("nan"))
    incomplete = pixel_record("cnp", metrics={"test_ic": {"pixel_err": 30.0}})
    _, rejected = judge(diverged, incomplete)
    assert [reason for _, reason in rejected] == [
        "non-finite metric test_cc.pixel_err = nan",
        "missing split test_cc, which the distractor/tiny table shows (from r0.json)"]


def test_only_records_of_the_pinned_data_decide_the_splits_of_a_table():
    stray = pixel_record("mystery")  # unknown method: it says nothing about the table
    incomplete = pixel_record("cnp", metrics={"test_ic": {"pixel_err": 30.0}})
    accepted, _ = judge(stray, incomplete)
    assert accepted == [incomplete]


def test_values_on_a_bound_or_within_rounding_of_it_are_accepted():
    edges = [pixel_record(ic=0.0, acc=1.0), pixel_record(seed=1, acc=1.0 + 1e-12),
             pixel_record(seed=2, acc=0.0)]
    assert judge(*edges) == (edges, [])


def test_an_adjusted_index_slightly_below_zero_is_a_possible_value():
    info = {**PIXELS, "cluster_ari": {"higher_is_better": True, "label": "ARI"}}
    record = pixel_record(metric_info=info, clustering={"splits": ["test_ic"], "tasks": 6, "categories": 2,
                                                        "scores": {"cluster_ari": -0.0065}})
    assert judge(record) == ([record], [])


def test_psnr_of_identical_images_is_infinite_and_cannot_be_averaged_into_a_table():
    record = make_record(ic=float("inf"))  # the factory's headline is PSNR
    assert judge(record)[1] == [("r0.json", "non-finite metric test_ic.psnr = inf")]


def test_a_submission_of_any_method_is_accepted_beside_the_run_it_re_scores():
    submitted = {"file": "p.jsonl", "format": "mvsuite-predictions-jsonl", "sha256": "a" * 64}
    run = make_record("cnp")
    resubmitted = make_record("cnp", method_version="submission", submission=submitted)  # same seed, label
    mine = make_record("my-method", method_version="submission", submission=submitted)
    accepted, rejected = validate([("a.json", run), ("b.json", resubmitted), ("c.json", mine),
                                   ("d.json", make_record("my-method"))], KNOWN, PINNED)
    assert accepted == [run, resubmitted, mine]
    assert rejected == [("d.json", "unknown method 'my-method'")]  # a run's method must be registered
