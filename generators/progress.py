"""The progress bars of long jobs (rich): shards done and samples per second, or items done.

Silent with ``--quiet`` or when stderr is not a terminal.
"""

from __future__ import annotations

import time

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn


class ShardProgress:
    def __init__(self, label: str, quiet: bool = False) -> None:
        console = Console(stderr=True)
        self._bar = Progress(
            TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("shards · {task.fields[rows]} samples · {task.fields[rate]:.1f} samples/s"),
            TimeElapsedColumn(), console=console, disable=quiet or not console.is_terminal,
        )
        self._label = label
        self._task = None
        self._rows = 0
        self._start = time.perf_counter()

    def start(self, total: int, done: int) -> None:
        self._start = time.perf_counter()
        self._bar.start()
        self._task = self._bar.add_task(self._label, total=total, completed=done, rows=0, rate=0.0)

    def advance(self, rows: int) -> None:
        self._rows += rows
        rate = self._rows / max(time.perf_counter() - self._start, 1e-9)
        self._bar.update(self._task, advance=1, rows=self._rows, rate=rate)

    def stop(self) -> None:
        self._bar.stop()


class ItemProgress:
    """A bar over single items (e.g. the images of an export): done of total and items per second."""

    def __init__(self, label: str, unit: str, quiet: bool = False) -> None:
        console = Console(stderr=True)
        self._bar = Progress(
            TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn(f"{unit} · {{task.fields[rate]:.1f}} {unit}/s"),
            TimeElapsedColumn(), console=console, disable=quiet or not console.is_terminal,
        )
        self._label = label
        self._task = None
        self._done = 0
        self._start = time.perf_counter()

    def start(self, total: int) -> None:
        self._start = time.perf_counter()
        self._bar.start()
        self._task = self._bar.add_task(self._label, total=total, rate=0.0)

    def advance(self, n: int = 1) -> None:
        self._done += n
        rate = self._done / max(time.perf_counter() - self._start, 1e-9)
        self._bar.update(self._task, advance=n, rate=rate)

    def stop(self) -> None:
        self._bar.stop()
