"""Result records: round trip, strict reading with a one-line reason, version 1 still read, atomic writing."""

import json
import math

import pytest

from leaderboard.records import (
    SCHEMA_VERSION,
    RecordError,
    ResultRecord,
    load_record,
    load_records,
    write_record,
)
from leaderboard.tables import row_name
from tests.leaderboard.factory import make_record


def as_dict(record: ResultRecord) -> dict:
    return json.loads(record.to_json())


def test_round_trip_through_json_and_a_file(tmp_path):
    record = make_record(variant="dark", git_commit=None, config={"lr": 0.001, "sizes": (3, 4)})
    again = ResultRecord.from_json(record.to_json())
    assert again == record
    assert again.config["sizes"] == [3, 4]  # stored as JSON would give it back
    assert again.to_json() == record.to_json()
    path = tmp_path / "r.json"
    write_record(record, path)
    assert load_record(path) == record
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]  # no temporary file left behind


def test_json_lists_fields_in_schema_order_and_sorts_nested_keys():
    data = as_dict(make_record(config={"z": 1, "a": 2}))
    assert list(data)[:3] == ["schema_version", "method", "method_version"]
    assert data["schema_version"] == SCHEMA_VERSION == 2
    assert list(data["config"]) == ["a", "z"]
    assert list(data["metrics"]) == ["test_cc", "test_ic", "val_ic"]


def test_integers_where_floats_belong_are_read_as_floats():
    data = as_dict(make_record())
    data["train_seconds"] = 3
    data["metrics"]["test_ic"]["psnr"] = 50
    record = ResultRecord.from_json(json.dumps(data))
    assert type(record.train_seconds) is float and type(record.metrics["test_ic"]["psnr"]) is float


def test_non_finite_metrics_survive_a_round_trip_for_the_validator_to_reject():
    record = make_record(ic=float("nan"))
    assert math.isnan(ResultRecord.from_json(record.to_json()).metrics["test_ic"]["psnr"])


def _edit(change):
    data = as_dict(make_record())
    change(data)
    return json.dumps(data)


@pytest.mark.parametrize("change, reason", [
    (lambda d: d.pop("seed"), "missing field: seed"),
    (lambda d: [d.pop("seed"), d.pop("date")], "missing fields: seed, date"),
    (lambda d: d.update(colour="red"), "unknown field: colour"),
    (lambda d: d.update(schema_version=3), "schema_version 3 is not supported (this mvsuite reads 1, 2)"),
    (lambda d: d.update(schema_version=0), "schema_version 0 is not supported"),
    (lambda d: d.update(schema_version="1"), "schema_version '1' is not supported"),
    (lambda d: d.pop("schema_version"), "missing field: schema_version"),
    (lambda d: d.pop("label"), "missing field: label"),
    (lambda d: d.update(label=None), "field 'label': expected a string (required from schema_version 2)"),
    (lambda d: d.update(seed="0"), "field 'seed': expected an integer, got a string"),
    (lambda d: d.update(seed=True), "field 'seed': expected an integer, got a boolean"),
    (lambda d: d.update(seed=-1), "field 'seed': must not be negative"),
    (lambda d: d.update(steps=1.5), "field 'steps': expected an integer, got a number"),
    (lambda d: d.update(method=3), "field 'method': expected a string, got an integer"),
    (lambda d: d.update(method=""), "field 'method': must not be empty"),
    (lambda d: d.update(variant=[]), "field 'variant': expected a string, got a list"),
    (lambda d: d.update(config=[1]), "field 'config': expected an object, got a list"),
    (lambda d: d.update(fingerprint="abc"), "field 'fingerprint': expected 64 lowercase hex"),
    (lambda d: d.update(date="yesterday"), "field 'date': not an ISO 8601 date"),
    (lambda d: d.update(train_seconds=-1), "field 'train_seconds': must be a finite number of seconds"),
    (lambda d: d["metrics"]["test_ic"].update(psnr="high"),
     "field 'metrics.test_ic.psnr': expected a number, got a string"),
    (lambda d: d["metrics"].update(test=d["metrics"]["test_ic"]), "unknown split 'test'"),
    (lambda d: d["metrics"].update(test_ic=[0.5]), "field 'metrics.test_ic': expected an object, got a list"),
    (lambda d: d["metric_info"]["psnr"].update(higher_is_better="yes"),
     "field 'metric_info.psnr.higher_is_better': expected a boolean, got a string"),
    (lambda d: d["metric_info"]["psnr"].pop("label"), "expected exactly the keys higher_is_better, label"),
    (lambda d: d["metric_info"].pop("psnr"), "headline 'psnr' has no entry in metric_info"),
    (lambda d: d["metric_info"].pop("rot_err_deg"), "rot_err_deg not in metric_info"),
    (lambda d: d["software"].update(numpy=1), "field 'software.numpy': expected a string, got an integer"),
])
def test_bad_records_are_rejected_with_a_one_line_reason(change, reason):
    with pytest.raises(RecordError) as info:
        ResultRecord.from_json(_edit(change))
    assert reason in str(info.value)
    assert "\n" not in str(info.value)


def _version_1(label: bool = True) -> dict:
    data = as_dict(make_record()) | {"schema_version": 1}
    return data if label else {k: v for k, v in data.items() if k != "label"}


def test_a_version_1_record_reads_without_a_label_and_writes_back_the_same_bytes():
    text = json.dumps(_version_1(label=False), indent=2) + "\n"
    record = ResultRecord.from_json(text)
    assert (record.schema_version, record.label, row_name(record)) == (1, None, "context-mean")
    assert record.to_json() == text
    assert ResultRecord.from_json(json.dumps(_version_1())).label == "context-mean"  # or with one
    data = _version_1(label=False)
    data.pop("seed")
    with pytest.raises(RecordError, match="missing field: seed"):  # as strict about the rest
        ResultRecord.from_json(json.dumps(data))


def test_a_new_record_is_written_with_the_current_version():
    assert make_record().schema_version == SCHEMA_VERSION
    with pytest.raises(RecordError, match="field 'label'"):
        make_record(label=None)
    assert make_record(label=None, schema_version=1).label is None


@pytest.mark.parametrize("text, reason", [("{", "not JSON"), ("[1, 2]", "not a JSON object but a list"),
                                          (b"\xff\xfe{", "not JSON")])
def test_unparsable_text_is_a_record_error(text, reason):
    with pytest.raises(RecordError, match=reason):
        ResultRecord.from_json(text)


def test_record_error_is_a_value_error_and_construction_is_checked_too():
    assert issubclass(RecordError, ValueError)
    with pytest.raises(RecordError, match="field 'fingerprint'"):
        make_record(fingerprint="F" * 64)


def test_load_records_pairs_each_path_with_a_record_or_its_error(tmp_path):
    good, bad, absent = tmp_path / "good.json", tmp_path / "bad.json", tmp_path / "absent.json"
    write_record(make_record(), good)
    bad.write_text("{}")
    loaded = load_records([good, bad, absent])
    assert [p for p, _ in loaded] == [str(good), str(bad), str(absent)]
    assert loaded[0][1] == make_record()
    assert isinstance(loaded[1][1], RecordError) and "missing field" in str(loaded[1][1])
    assert isinstance(loaded[2][1], RecordError)
    assert str(loaded[2][1]) == "cannot read: No such file or directory"
