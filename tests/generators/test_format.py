"""The on-disk format: layout, Arrow schema, compression, and third-party readers."""

import io
import json
import re

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from generators.dataset import open_dataset


def _shards(root):
    return sorted((root / "data").glob("*.parquet"))


def test_layout(toy_dataset):
    assert sorted(p.name for p in toy_dataset.iterdir()) == ["croissant.json", "data", "dataset.json"]
    names = [p.name for p in _shards(toy_dataset)]
    assert all(re.fullmatch(r"(train|val_ic|test_ic|test_cc)-\d{5}-of-\d{5}\.parquet", n) for n in names)
    card = json.loads((toy_dataset / "dataset.json").read_text())
    assert set(card["splits"]) == {"train", "val_ic", "test_ic", "test_cc"}
    assert card["config"]["objects_per_category"] == 4 and card["seed"] == 0
    assert card["recipe_version"] == "1.0.0" and "pyarrow" in card["software"]
    assert {s["file"] for s in card["shards"]} == {f"data/{n}" for n in names}
    for n in names:
        split, part, parts = re.fullmatch(r"(.+)-(\d{5})-of-(\d{5})\.parquet", n).groups()
        assert int(part) < int(parts) == card["splits"][split]["shards"]


def test_schema_and_compression(toy_dataset):
    path = _shards(toy_dataset)[0]
    schema = pq.read_schema(path)
    assert schema.field("image").type == pa.struct([("bytes", pa.binary()), ("path", pa.string())])
    assert schema.field("depth").type == pa.binary()
    assert schema.field("R").type == pa.list_(pa.float64(), 9)
    assert schema.field("t").type == pa.list_(pa.float64(), 3)
    hf = json.loads(schema.metadata[b"huggingface"])["info"]["features"]
    assert hf["image"] == {"_type": "Image"} and hf["mask"] == {"_type": "Image"}
    meta = pq.ParquetFile(path).metadata.row_group(0)
    by_name = {meta.column(i).path_in_schema: meta.column(i).compression for i in range(meta.num_columns)}
    assert by_name["image.bytes"] == "UNCOMPRESSED" and by_name["depth"] == "UNCOMPRESSED"
    assert by_name["R.list.element"] == "ZSTD" and by_name["category"] == "ZSTD"


def test_huggingface_datasets_reads_images(toy_dataset):
    import datasets

    files = [str(p) for p in _shards(toy_dataset) if p.name.startswith("train-")]
    hf = datasets.load_dataset("parquet", data_files={"train": files}, split="train")
    assert isinstance(hf.features["image"], datasets.Image)
    ours = open_dataset(toy_dataset)
    assert len(hf) == ours.num_rows("train")
    for i in (0, len(hf) - 1):
        row = ours.get("train", i, ["image", "mask", "R"])
        assert np.array_equal(np.asarray(hf[i]["image"]), row["image"])
        assert np.array_equal(np.asarray(hf[i]["mask"]), row["mask"])
        assert np.allclose(np.asarray(hf[i]["R"]).reshape(3, 3), row["R"])


def test_mlcroissant_iterates_records(toy_dataset):
    import mlcroissant

    ds = mlcroissant.Dataset(jsonld=str(toy_dataset / "croissant.json"))
    records = list(ds.records(record_set="samples"))
    ours = open_dataset(toy_dataset)
    assert len(records) == sum(ours.num_rows(s) for s in ours.splits)
    splits = {r["samples/split"].decode() for r in records}
    assert splits == set(ours.splits)
    first = records[0]
    image = np.asarray(first["samples/image"])
    assert image.shape == (32, 32, 3) and image.dtype == np.uint8
    assert first["samples/category"].decode() in {"disc", "square", "ring", "cross", "bar"}


def test_exr_bytes_in_shard_read_exactly_by_opencv_and_openexr(toy_dataset):
    import cv2
    import OpenEXR

    train0 = toy_dataset / "data" / "train-00000-of-00002.parquet"
    table = pq.read_table(train0, columns=["depth"])
    raw = table.column("depth")[0].as_py()
    ours = open_dataset(toy_dataset).get("train", 0, ["depth"])["depth"]
    by_cv2 = cv2.imdecode(np.frombuffer(raw, np.uint8), cv2.IMREAD_UNCHANGED)
    with OpenEXR.File(io.BytesIO(raw), separate_channels=True) as exr:
        by_exr = np.array(exr.channels()["Y"].pixels)
    assert ours.dtype == np.float32 and ours.max() > 0
    assert np.array_equal(by_cv2, ours) and np.array_equal(by_exr, ours)
