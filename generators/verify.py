"""``mvgen verify``: checksums, schema and row counts of every shard, and checksums of every file
beside the shards, against the card."""

from __future__ import annotations

import pyarrow.parquet as pq

from generators.card import CARD_FILE, CROISSANT_FILE
from generators.dataset import Dataset, open_dataset
from generators.shards import file_sha256, schema_matches


def verify_dataset(location: str) -> list[str]:
    """Every problem found, one line each naming the file; empty when the dataset is intact."""
    dataset = open_dataset(location)
    storage, card = dataset.storage, dataset.card
    problems = []
    if not storage.exists(CROISSANT_FILE):
        problems.append(f"{CROISSANT_FILE}: missing")
    listed = {s.file for s in card.shards}
    for name in storage.listdir("data"):
        if f"data/{name}" not in listed:
            problems.append(f"data/{name}: not listed in {CARD_FILE}")
    for shard in card.shards:
        if not storage.exists(shard.file):
            problems.append(f"{shard.file}: missing")
            continue
        if file_sha256(storage, shard.file) != shard.sha256:
            problems.append(f"{shard.file}: sha256 differs from the card")
            continue
        try:
            with storage.open_input(shard.file) as f:
                footer = pq.ParquetFile(f).metadata
        except (OSError, ValueError) as exc:
            problems.append(f"{shard.file}: unreadable Parquet ({exc})")
            continue
        if not schema_matches(footer, dataset.features):
            problems.append(f"{shard.file}: schema differs from the card's features")
        if footer.num_rows != shard.rows:
            problems.append(f"{shard.file}: {footer.num_rows} rows, the card says {shard.rows}")
    return problems + _file_problems(dataset)


def _file_problems(dataset: Dataset) -> list[str]:
    storage, files = dataset.storage, dataset.card.files
    listed = {f.file for f in files}
    problems = [f"{folder}/{name}: not listed in {CARD_FILE}"
                for folder in sorted({f.file.rpartition("/")[0] for f in files})
                for name in storage.listdir(folder) if f"{folder}/{name}" not in listed]
    for info in files:
        if not storage.exists(info.file):
            problems.append(f"{info.file}: missing")
        elif file_sha256(storage, info.file) != info.sha256:
            problems.append(f"{info.file}: sha256 differs from the card")
    return problems
