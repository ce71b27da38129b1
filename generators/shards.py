"""Parquet shards: writing one shard atomically, and reading its footer's metadata and schema back.

Media columns (PNG structs, EXR bytes) are stored uncompressed (they are compressed already) and
without statistics; numeric and string columns are zstd-compressed. Row groups hold about
`ROW_GROUP_BYTES` of encoded data, so a reader can fetch one group at a time.
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from generators.features import Feature, Value, arrow_schema, leaf_paths
from generators.recipe import Sample, ShardSpec
from generators.storage import Storage

ROW_GROUP_BYTES = 96 * 2**20
META_KEY = b"mvsuite"


@dataclass(frozen=True)
class ShardInfo:
    """What the card records of one finished shard."""

    file: str
    split: str
    rows: int
    bytes: int
    sha256: str
    categories: dict[str, int] = field(default_factory=dict)
    totals: dict[str, int] = field(default_factory=dict)  # sums of the recipe's `totals` columns

    def to_dict(self) -> dict[str, Any]:
        data = {"file": self.file, "split": self.split, "rows": self.rows, "bytes": self.bytes,
                "sha256": self.sha256, "categories": dict(self.categories)}
        return {**data, "totals": dict(self.totals)} if self.totals else data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ShardInfo:
        return cls(**data)


def shard_schema(features: dict[str, Feature], meta: dict[str, Any]) -> pa.Schema:
    schema = arrow_schema(features)
    return schema.with_metadata({**schema.metadata, META_KEY: json.dumps(meta, sort_keys=True).encode()})


def _media_bytes(value: Any) -> int:
    if isinstance(value, dict):
        return len(value["bytes"])
    return len(value) if isinstance(value, bytes) else 8


def write_shard(
    storage: Storage,
    spec: ShardSpec,
    features: dict[str, Feature],
    samples: Iterable[Sample],
    meta: dict[str, Any],
    totals: tuple[str, ...] = (),
) -> ShardInfo:
    """Encode ``samples`` and write them as ``spec.filename``, atomically; checks the row count.
    The integer columns named in ``totals`` are summed into the shard's info (and so the card)."""
    schema = shard_schema(features, meta)
    names = list(features)
    media = [p for n in names if features[n].media for p in leaf_paths(n, features[n])]
    plain = [p for n in names if not features[n].media for p in leaf_paths(n, features[n])]
    categories: Counter[str] = Counter()
    sums: dict[str, int] = dict.fromkeys(totals, 0)
    rows = 0
    storage.makedirs(spec.filename.rpartition("/")[0])
    # The writer is closed (its footer written) before the stream, also when a sample fails or
    # Ctrl-C arrives: else its __del__ writes to a closed stream and prints a traceback. The
    # temporary it wrote is then deleted by `atomic_output`.
    with storage.atomic_output(spec.filename) as stream, pq.ParquetWriter(
            stream, schema, compression={**dict.fromkeys(media, "none"), **dict.fromkeys(plain, "zstd")},
            use_dictionary=[n for n in names if isinstance(features[n], Value)], write_statistics=plain,
    ) as writer:
        columns: dict[str, list] = {n: [] for n in names}
        pending = 0
        for sample in samples:
            if set(sample) != set(names):
                raise ValueError(f"sample keys {sorted(sample)} differ from features {names}")
            for n in names:
                value = features[n].encode(sample[n])
                columns[n].append(value)
                pending += _media_bytes(value)
            if "category" in sample:
                categories[str(sample["category"])] += 1
            for n in totals:
                sums[n] += int(sample[n])
            rows += 1
            if pending >= ROW_GROUP_BYTES:
                writer.write_table(pa.Table.from_pydict(columns, schema=schema))
                columns, pending = {n: [] for n in names}, 0
        if columns[names[0]] or rows == 0:
            writer.write_table(pa.Table.from_pydict(columns, schema=schema))
        if rows != spec.num_rows:
            raise RuntimeError(f"{spec.filename}: recipe made {rows} samples, planned {spec.num_rows}")
    return ShardInfo(spec.filename, spec.split, rows, storage.size(spec.filename),
                     file_sha256(storage, spec.filename), dict(sorted(categories.items())), sums)


def file_sha256(storage: Storage, rel: str) -> str:
    digest = hashlib.sha256()
    with storage.open_input(rel) as f:
        while chunk := f.read(8 * 2**20):
            digest.update(chunk)
    return digest.hexdigest()


def footer_meta(footer: pq.FileMetaData) -> dict[str, Any]:
    raw = (footer.metadata or {}).get(META_KEY)
    return json.loads(raw) if raw else {}


def schema_matches(footer: pq.FileMetaData, features: dict[str, Feature]) -> bool:
    expected = arrow_schema(features)
    got = footer.schema.to_arrow_schema()
    return got.remove_metadata().equals(expected.remove_metadata())
