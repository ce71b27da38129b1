"""Where a dataset lives: a local folder or a ``pyarrow.fs`` URI, with atomic writes.

Every file is written under a temporary name in its final folder, flushed to disk (fsync, on local
storage) and then renamed, so a reader or a resumed run never sees half a file.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import uuid
from collections.abc import Iterator
from pathlib import Path

import pyarrow as pa
import pyarrow.fs as pafs

from generators.errors import UsageError

TMP_PREFIX = ".tmp-"


class Storage:
    """A dataset root on some filesystem; paths below it are ``/``-separated and relative."""

    def __init__(self, location: str | os.PathLike[str]) -> None:
        location = os.fspath(location)
        self.location = location
        if not location.strip() or "\0" in location:
            raise UsageError(f"{location!r} is not a folder or a URI")
        if "://" in location:
            try:
                self.fs, self.root = pafs.FileSystem.from_uri(location)
            except (pa.ArrowInvalid, ValueError, OSError) as exc:
                raise UsageError(f"cannot open {location!r}: {str(exc).splitlines()[0]}") from exc
        else:
            self.fs, self.root = pafs.LocalFileSystem(), location
        self.local = isinstance(self.fs, pafs.LocalFileSystem)
        if self.local:  # as a plain path: "out/../x" is x, whether or not out exists
            self.root = os.path.abspath(self.root)

    def path(self, rel: str) -> str:
        return f"{self.root.rstrip('/')}/{rel}" if rel else self.root

    def exists(self, rel: str) -> bool:
        return self.fs.get_file_info(self.path(rel)).type != pafs.FileType.NotFound

    def size(self, rel: str) -> int:
        return self.fs.get_file_info(self.path(rel)).size

    def listdir(self, rel: str) -> list[str]:
        info = self.fs.get_file_info(pafs.FileSelector(self.path(rel), allow_not_found=True))
        return sorted(i.base_name for i in info)

    def walk(self, rel: str) -> tuple[list[str], list[str]]:
        """(files, folders) below folder ``rel`` at any depth, as paths relative to the root."""
        start = len(self.root.rstrip("/")) + 1
        infos = self.fs.get_file_info(pafs.FileSelector(self.path(rel), allow_not_found=True, recursive=True))
        files = sorted(i.path[start:] for i in infos if i.type == pafs.FileType.File)
        folders = sorted(i.path[start:] for i in infos if i.type == pafs.FileType.Directory)
        return files, folders

    def bytes_under(self, rel: str) -> int:
        """The bytes of the files below folder ``rel``, at any depth."""
        infos = self.fs.get_file_info(pafs.FileSelector(self.path(rel), allow_not_found=True, recursive=True))
        return sum(i.size for i in infos if i.type == pafs.FileType.File)

    def nearest_existing(self) -> Path:
        """The root, or the nearest folder above it that exists (local storage)."""
        path = Path(self.root)
        while not path.exists() and path != path.parent:
            path = path.parent
        return path

    def remove_empty_folders(self, stop: Path) -> None:
        """Remove the root and the folders above it while they are empty, up to (not) ``stop``
        (local storage): undo the folders a make created."""
        path = Path(self.root)
        while self.local and stop in path.parents and path.is_dir() and not any(path.iterdir()):
            path.rmdir()
            path = path.parent

    def free_bytes(self) -> int | None:
        """Free space where the root is (or would be made), on local storage; None elsewhere."""
        if not self.local:
            return None
        try:
            return shutil.disk_usage(self.nearest_existing()).free
        except OSError:
            return None

    def makedirs(self, rel: str) -> None:
        try:
            self.fs.create_dir(self.path(rel), recursive=True)
        except OSError as exc:
            raise UsageError(f"cannot write to {self.location!r}: {exc}") from exc

    def check_can_write(self) -> None:
        """Fail early, as a usage error and without writing anything, where the root plainly cannot
        be written (local storage): it, or the nearest folder above it, is a file or read-only."""
        if not self.local:
            return
        path = self.nearest_existing()
        if not path.is_dir():
            raise UsageError(f"cannot write to {self.location!r}: {path} is a file, not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise UsageError(f"cannot write to {self.location!r}: {path} is not writable")

    def check_writable(self) -> None:
        """Fail early, as a usage error, when the output cannot be written."""
        self.makedirs("")
        probe = f"{TMP_PREFIX}probe-{uuid.uuid4().hex}"
        try:
            self.write_bytes(probe, b"")
        except OSError as exc:
            raise UsageError(f"cannot write to {self.location!r}: {exc}") from exc
        self.delete(probe)

    def read_bytes(self, rel: str) -> bytes:
        with self.fs.open_input_file(self.path(rel)) as f:
            return f.read()

    def open_input(self, rel: str):  # -> pyarrow.NativeFile
        return self.fs.open_input_file(self.path(rel))

    def delete(self, rel: str) -> None:
        info = self.fs.get_file_info(self.path(rel))
        if info.type == pafs.FileType.Directory:
            self.fs.delete_dir(self.path(rel))
        elif info.type == pafs.FileType.File:
            self.fs.delete_file(self.path(rel))

    @contextlib.contextmanager
    def atomic_output(self, rel: str) -> Iterator[object]:
        """Yield a writable stream; on success the data appears at ``rel`` all at once."""
        folder, _, name = rel.rpartition("/")
        tmp = f"{folder + '/' if folder else ''}{TMP_PREFIX}{name}.{os.getpid()}.{uuid.uuid4().hex[:8]}"
        try:
            with self.fs.open_output_stream(self.path(tmp)) as stream:
                yield stream
            if self.local:
                _fsync(self.path(tmp))
            self.fs.move(self.path(tmp), self.path(rel))
            if self.local:
                _fsync(os.path.dirname(self.path(rel)))
        except BaseException:
            with contextlib.suppress(OSError):
                self.fs.delete_file(self.path(tmp))
            raise

    def write_bytes(self, rel: str, data: bytes) -> None:
        with self.atomic_output(rel) as stream:
            stream.write(data)

    def remove_temporaries(self, rel: str) -> list[str]:
        """Delete what interrupted writes left behind in folder ``rel``; return their names."""
        stale = [n for n in self.listdir(rel) if n.startswith(TMP_PREFIX)]
        for name in stale:
            self.delete(f"{rel}/{name}" if rel else name)
        return stale


def _fsync(path: str) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def staged_folder(target: os.PathLike[str] | str, prefix: str = ".tmp-") -> Iterator[Path]:
    """A temporary folder next to ``target`` (a local path) that is renamed to ``target`` when the
    block ends, or removed if it raises: a folder of exports appears whole or not at all. An
    existing ``target`` must be empty (the caller checks); a folder that cannot be made there is
    a UsageError."""
    target = Path(target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=prefix, dir=target.parent))
    except OSError as exc:
        raise UsageError(f"cannot write {target}: {exc.strerror}") from exc
    try:
        yield staging
        if target.exists():
            target.rmdir()
        staging.rename(target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
