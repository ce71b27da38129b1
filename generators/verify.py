"""``mvgen verify``: checksums, schema and row counts of every shard, and checksums of every file
beside the shards, against the card; and `require_intact`, the check every other reader of the
CLI (info, preview, export) makes before it shows or copies anything."""

from __future__ import annotations

from collections.abc import Sequence

import pyarrow.parquet as pq

from generators.card import CARD_FILE, CROISSANT_FILE
from generators.dataset import Dataset, open_dataset
from generators.errors import UsageError
from generators.shards import file_sha256, schema_matches


def checksum_problems(dataset: Dataset, splits: Sequence[str] | None = None, files: bool = True) -> list[str]:
    """The card-listed files (the shards of ``splits``, default all, and the files beside them
    unless not ``files``) that are missing or whose sha256 differs from the card: what a consumer
    must refuse before reading a row."""
    storage, problems = dataset.storage, []
    shards = [s for s in dataset.card.shards if splits is None or s.split in splits]
    for info in [*shards, *(dataset.card.files if files else [])]:
        try:
            if not storage.exists(info.file):
                problems.append(f"{info.file}: missing")
            elif storage.size(info.file) != info.bytes:  # truncated or grown: no need to hash it
                problems.append(f"{info.file}: sha256 differs from the card ({storage.size(info.file)} "
                                f"bytes, the card says {info.bytes})")
            elif file_sha256(storage, info.file) != info.sha256:
                problems.append(f"{info.file}: sha256 differs from the card")
        except OSError as exc:
            problems.append(f"{info.file}: cannot read ({exc})")
    return problems


def require_intact(dataset: Dataset, splits: Sequence[str] | None = None, files: bool = True) -> None:
    """Refuse, in one line, a dataset whose shards (of ``splits``) or files differ from its card."""
    problems = checksum_problems(dataset, splits, files)
    if problems:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        location = dataset.storage.location
        raise UsageError(f"{location} is damaged: {problems[0]}{more}; see: mvgen verify {location}")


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
