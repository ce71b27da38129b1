import numpy as np
import pytest

from generators import media
from generators.dataset import open_dataset
from generators.errors import UsageError


def test_splits_counts_and_rows(toy_dataset):
    ds = open_dataset(toy_dataset)
    assert ds.splits == ["train", "val_ic", "test_ic", "test_cc"]
    # tiny: 4 objects per category, half held out (1 val, 1 test), 3 views each
    assert [ds.num_rows(s) for s in ds.splits] == [24, 12, 12, 12]
    row = next(ds.iter_rows("train"))
    assert row["image"].shape == (32, 32, 3) and row["image"].dtype == np.uint8
    assert row["mask"].shape == (32, 32)
    assert row["depth"].dtype == np.float32 and row["depth"].shape == (32, 32)
    assert row["R"].shape == (3, 3) and row["R"].dtype == np.float64
    assert np.allclose(row["R"] @ row["R"].T, np.eye(3))
    assert row["t"].shape == (3,) and isinstance(row["category"], str)


def test_every_object_in_exactly_one_split(toy_dataset):
    ds = open_dataset(toy_dataset)
    seen = {}
    for split in ds.splits:
        for row in ds.iter_rows(split, ["category", "object"]):
            key = (row["category"], row["object"])
            assert seen.setdefault(key, split) == split
    assert {c for (c, _), s in seen.items() if s == "test_cc"} == {"bar"}
    assert "bar" not in {c for (c, _), s in seen.items() if s != "test_cc"}


def test_random_access_matches_iteration(toy_dataset):
    ds = open_dataset(toy_dataset)
    rows = list(ds.iter_rows("train"))
    for i in (0, 7, 12, len(rows) - 1):
        got = ds.get("train", i)
        for key, value in rows[i].items():
            assert np.array_equal(got[key], value)
    with pytest.raises(IndexError):
        ds.get("train", len(rows))


def test_column_projection_decodes_no_images(toy_dataset, monkeypatch):
    ds = open_dataset(toy_dataset)

    def forbidden(*_):
        raise AssertionError("decoded an image while reading labels")

    monkeypatch.setattr(media, "decode_png", forbidden)
    monkeypatch.setattr(media, "decode_exr", forbidden)
    labels = list(ds.iter_rows("test_cc", ["centre", "category"]))
    assert len(labels) == 12 and set(labels[0]) == {"centre", "category"}
    assert ds.get("val_ic", 3, ["t"])["t"].shape == (3,)
    table = ds.read_table("train", ["category", "object"])
    assert table.num_rows == 24 and table.column_names == ["category", "object"]


def test_bad_names_are_usage_errors(toy_dataset, tmp_path):
    ds = open_dataset(toy_dataset)
    with pytest.raises(UsageError, match="no split"):
        ds.num_rows("nope")
    with pytest.raises(UsageError, match="no column"):
        next(ds.iter_rows("train", ["nope"]))
    with pytest.raises(UsageError, match="not a dataset"):
        open_dataset(tmp_path)
