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
    return {"val_ic": {"add_01": 1.0}, **splits}


@pytest.mark.parametrize("bad, reason", [
    (RecordError("missing field: seed"), "bad record: missing field: seed"),
    (OSError(13, "Permission denied"), "unreadable: PermissionError: [Errno 13] Permission denied"),
    (make_record("mystery"), "unknown method 'mystery'"),
    (make_record(dataset="mcms"), "unknown dataset/preset mcms/tiny (no pinned fingerprint)"),
    (make_record(preset="paper"), "unknown dataset/preset distractor/paper (no pinned fingerprint)"),
    (make_record(fingerprint=OTHER_FINGERPRINT),
     "fingerprint ffffffffffff… differs from the pinned 0123456789ab… for distractor/tiny"),
    (make_record(ic=float("nan")), "non-finite metric test_ic.add_01 = nan"),
    (make_record(err=float("inf")), "non-finite metric test_cc.rot_err = inf"),
    (make_record(metrics=_metrics(test_ic={"rot_err": 1.0})),
     "missing metric: headline 'add_01' not in test_ic"),
    (make_record(metrics=_metrics(test_ic={"add_01": 1.0}, test_cc={})),
     "missing metric: headline 'add_01' not in test_cc"),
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
    record = make_record(metrics=_metrics(test_ic={"add_01": 1.0}))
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
    info = {"add_01": {"higher_is_better": False, "label": "ADD-0.1d (%)"},
            "rot_err": {"higher_is_better": False, "label": "rot. err (°)"}}
    accepted, rejected = judge(
        make_record(),
        make_record("cnp", headline="rot_err"),
        make_record("cnp", metric_info=info),
        make_record(seed=1, method_version="2"),
    )
    assert accepted == [make_record()]
    assert rejected == [
        ("r1.json", "headline 'rot_err' differs from 'add_01' in r0.json for distractor/tiny"),
        ("r2.json", "metric_info for 'add_01' differs from r0.json for distractor/tiny"),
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
