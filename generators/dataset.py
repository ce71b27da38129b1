"""Reading a dataset: ``open_dataset(path)`` -> `Dataset`.

Rows come back as dicts of decoded values (numpy arrays for images, maps and arrays). Only the
requested columns are read and decoded, so reading labels never touches image bytes; random access
reads one row group and keeps the last one in memory. The files beside the shards (the card's
``files``, e.g. the meshes of an MCMS dataset's objects) are read with `Dataset.file` and
`Dataset.mesh`; the label conventions of the recipe are ``dataset.card.labels``.
"""

from __future__ import annotations

import bisect
import contextlib
import os
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, Any

import pyarrow as pa
import pyarrow.parquet as pq

from generators.card import CARD_FILE, DatasetCard
from generators.errors import UsageError
from generators.features import Feature, from_dict
from generators.shards import ShardInfo
from generators.storage import Storage

if TYPE_CHECKING:
    import trimesh


class Dataset:
    def __init__(self, location: str | os.PathLike[str]) -> None:
        self.storage = Storage(location)
        if not self.storage.exists(CARD_FILE):
            raise UsageError(f"{self.storage.location} is not a dataset (no {CARD_FILE})")
        try:
            self.card = DatasetCard.from_json(self.storage.read_bytes(CARD_FILE).decode())
            self.features: dict[str, Feature] = {n: from_dict(f) for n, f in self.card.features.items()}
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise UsageError(f"{self.storage.location}/{CARD_FILE} is not a valid card: {reason}") from exc
        self._shards: dict[str, list[ShardInfo]] = {}
        for shard in self.card.shards:
            self._shards.setdefault(shard.split, []).append(shard)
        self._files: dict[str, pq.ParquetFile] = {}
        self._listed = {f.file for f in self.card.files}
        self._cached: tuple[tuple[str, int, tuple[str, ...]], pa.Table] | None = None

    @property
    def splits(self) -> list[str]:
        return list(self._shards)

    def num_rows(self, split: str) -> int:
        return sum(s.rows for s in self._split(split))

    def __repr__(self) -> str:
        rows = ", ".join(f"{s}={self.num_rows(s)}" for s in self.splits)
        return f"Dataset({self.card.name!r}, {rows})"

    def _split(self, split: str) -> list[ShardInfo]:
        if split not in self._shards:
            raise UsageError(f"no split {split!r} (has: {', '.join(self.splits)})")
        return self._shards[split]

    def _columns(self, columns: Sequence[str] | None) -> tuple[str, ...]:
        if columns is None:
            return tuple(self.features)
        unknown = [c for c in columns if c not in self.features]
        if unknown:
            raise UsageError(f"no column {unknown[0]!r} (has: {', '.join(self.features)})")
        return tuple(columns)

    @contextlib.contextmanager
    def _reading(self, file: str) -> Iterator[None]:
        """A shard that cannot be read (missing, truncated, not Parquet) as a one-line `UsageError`."""
        try:
            yield
        except (OSError, ValueError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise UsageError(f"{self.storage.location}: cannot read {file} ({reason}); "
                             f"see: mvgen verify {self.storage.location}") from exc

    def _parquet(self, file: str) -> pq.ParquetFile:
        if file not in self._files:
            with self._reading(file):
                self._files[file] = pq.ParquetFile(self.storage.open_input(file))
        return self._files[file]

    def _decode(self, table: pa.Table, columns: tuple[str, ...]) -> Iterator[dict[str, Any]]:
        data = {c: table.column(c).to_pylist() for c in columns}
        for i in range(table.num_rows):
            yield {c: self.features[c].decode(data[c][i]) for c in columns}

    def iter_rows(self, split: str, columns: Sequence[str] | None = None) -> Iterator[dict[str, Any]]:
        """Rows of ``split`` in order, decoded, one row group in memory at a time."""
        cols = self._columns(columns)
        for shard in self._split(split):
            parquet = self._parquet(shard.file)
            for group in range(parquet.num_row_groups):
                with self._reading(shard.file):
                    table = parquet.read_row_group(group, columns=list(cols))
                yield from self._decode(table, cols)

    def read_table(self, split: str, columns: Sequence[str]) -> pa.Table:
        """The raw (undecoded) Arrow columns of a whole split, e.g. all labels at once."""
        cols = list(self._columns(columns))
        tables = []
        for shard in self._split(split):
            parquet = self._parquet(shard.file)
            with self._reading(shard.file):
                tables.append(parquet.read(columns=cols))
        return pa.concat_tables(tables)

    def get(self, split: str, index: int, columns: Sequence[str] | None = None) -> dict[str, Any]:
        """Row ``index`` of ``split`` (0-based over the whole split), decoded."""
        cols = self._columns(columns)
        shards = self._split(split)
        total = sum(s.rows for s in shards)
        if not 0 <= index < total:
            raise IndexError(f"{split}[{index}] out of range ({total} rows)")
        for shard in shards:
            if index < shard.rows:
                break
            index -= shard.rows
        parquet = self._parquet(shard.file)
        starts = [0]
        for g in range(parquet.num_row_groups):
            starts.append(starts[-1] + parquet.metadata.row_group(g).num_rows)
        group = bisect.bisect_right(starts, index) - 1
        key = (shard.file, group, cols)
        if self._cached is None or self._cached[0] != key:
            with self._reading(shard.file):
                self._cached = (key, parquet.read_row_group(group, columns=list(cols)))
        row = self._cached[1].slice(index - starts[group], 1)
        return next(self._decode(row, cols))

    def file(self, name: str) -> bytes:
        """The bytes of a file the card lists beside the shards (``assets/...``)."""
        if name not in self._listed:
            raise UsageError(f"{self.card.name} holds no file {name!r} (made by an older recipe version?)")
        with self._reading(name):
            return self.storage.read_bytes(name)

    def mesh(self, reference: str) -> trimesh.Trimesh:
        """The mesh file ``reference`` (a PLY the card lists, e.g. an MCMS ``meshes`` entry) as a
        trimesh, vertices and faces as stored (object frame, metres, at the stored scale), with
        its vertex colours where the file has them."""
        import trimesh

        from generators.ply import read_ply

        mesh = read_ply(self.file(reference))
        return trimesh.Trimesh(mesh["vertices"], mesh["faces"], vertex_colors=mesh.get("colors"),
                               process=False)


def open_dataset(location: str | os.PathLike[str]) -> Dataset:
    return Dataset(location)
