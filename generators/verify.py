"""``mvgen verify``: checksums, schema and row counts of every shard, and checksums of every file
beside the shards, against the card."""

from __future__ import annotations

import pyarrow.parquet as pq

from generators.card import CARD_FILE, CROISSANT_FILE
from generators.dataset import Dataset, open_dataset
from generators.shards import file_sha256, schema_matches


def checksum_problems(dataset: Dataset) -> list[str]:
    """The card-listed files (shards and files beside them) that are missing or whose sha256
    differs from the card: what a consumer must refuse before reading a row."""
    storage, problems = dataset.storage, []
    for info in [*dataset.card.shards, *dataset.card.files]:
        if not storage.exists(info.file):
            problems.append(f"{info.file}: missing")
        elif file_sha256(storage, info.file) != info.sha256:
            problems.append(f"{info.file}: sha256 differs from the card")
    return problems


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
    for folder in sorted({f.file.rpartition("/")[0] for f in card.files}):
        problems += [f"{folder}/{name}: not listed in {CARD_FILE}" for name in storage.listdir(folder)
                     if f"{folder}/{name}" not in {f.file for f in card.files}]
    damaged = checksum_problems(dataset)
    problems += damaged
    skip = {line.partition(":")[0] for line in damaged}
    for shard in card.shards:
        if shard.file in skip:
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
    return problems
