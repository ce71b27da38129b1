"""Throughput of the dataset format: writing, reading and label-only reading of one shard."""

from __future__ import annotations

import tempfile
import time

import numpy as np

from benchmarks.perf import Figure
from generators.features import Array, FloatMap, Image, Value
from generators.recipe import ShardSpec
from generators.shards import write_shard
from generators.storage import Storage


def _samples(n: int, size: int):
    rng = np.random.default_rng(0)
    yy, xx = np.mgrid[:size, :size]
    for i in range(n):
        # smooth content, like a rendering, so PNG sizes are realistic
        image = (127 + 100 * np.sin(xx[..., None] / (5 + i % 7) + np.arange(3))).astype(np.uint8)
        depth = (1.0 + 0.1 * np.cos(yy / 9.0) + rng.normal(0, 1e-3, (size, size))).astype(np.float32)
        yield {"image": image, "depth": depth, "R": np.eye(3), "t": rng.normal(size=3),
               "category": "mug", "object": i}


def run(quick: bool = False) -> list[Figure]:
    from generators.card import DatasetCard
    from generators.dataset import Dataset
    from generators.features import to_dict

    n, size = (200 if quick else 1000), 128
    features = {"image": Image(3), "depth": FloatMap(), "R": Array("float64", (3, 3)),
                "t": Array("float64", (3,)), "category": Value("string"), "object": Value("int64")}
    spec = ShardSpec("train", n, index=0)
    with tempfile.TemporaryDirectory() as tmp:
        storage = Storage(tmp)
        start = time.perf_counter()
        info = write_shard(storage, spec, features, _samples(n, size), {"identity": "perf"})
        write_s = time.perf_counter() - start
        card = DatasetCard("perf", "", "perf", "x:y", "0", None, 0, {},
                           {k: to_dict(f) for k, f in features.items()}, [info])
        storage.write_bytes("dataset.json", card.to_json().encode())
        ds = Dataset(tmp)
        start = time.perf_counter()
        rows = sum(1 for _ in ds.iter_rows("train"))
        read_s = time.perf_counter() - start
        start = time.perf_counter()
        labels = sum(1 for _ in ds.iter_rows("train", ["R", "t", "category"]))
        label_s = time.perf_counter() - start
    assert rows == labels == n
    case = f"shards ({n} samples, {size}x{size} RGB PNG + EXR depth)"
    return [
        Figure(case, "write (encode + Parquet + sha256)", n / write_s, "samples/s"),
        Figure(case, "read and decode all columns", n / read_s, "samples/s"),
        Figure(case, "read labels only", n / label_s, "samples/s"),
        Figure(case, "bytes per sample", info.bytes / n / 1024, "KiB"),
    ]
