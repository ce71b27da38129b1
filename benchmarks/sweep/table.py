"""The sweep's live table: queued, running (step, latest validation), done and failed runs.

On a terminal it is a rich table redrawn in place; elsewhere (a log file, a CI job) one line per
event: a run started, finished, failed or run again.
"""

from __future__ import annotations

import sys
import time
from typing import TYPE_CHECKING

from rich.console import Console, Group
from rich.live import Live
from rich.table import Table

from benchmarks.sweep.worker import read_status

if TYPE_CHECKING:
    from benchmarks.sweep.schedule import SweepRun

_SHOWN_DONE = 8  # the latest finished runs the table keeps on screen


class LiveTable:
    def __init__(self, runs: list[SweepRun]) -> None:
        self.runs = runs
        self._console = Console(stderr=True)
        self._live = Live(console=self._console, auto_refresh=False) if self._console.is_terminal else None

    def __enter__(self) -> LiveTable:
        if self._live is not None:
            self._live.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._live is not None:
            self.refresh()
            self._live.stop()

    def event(self, run: SweepRun, what: str) -> None:
        if self._live is None:
            print(f"sweep: {run.id}: {what}", file=sys.stderr, flush=True)

    def refresh(self) -> None:
        if self._live is not None:
            self._live.update(self._render(), refresh=True)

    def _render(self) -> Group:
        counts = {s: sum(r.state == s for r in self.runs) for s in ("queued", "running", "done", "failed")}
        skipped = sum(r.state in ("skipped", "published") for r in self.runs)
        table = Table(box=None, pad_edge=False)
        table.add_column("run", overflow="fold")
        for column in ("state", "step", "validation", "time"):
            table.add_column(column)
        finished = [r for r in self.runs if r.state == "done"][-_SHOWN_DONE:]
        for run in [r for r in self.runs if r.state in ("running", "failed")] + finished:
            status = read_status(run.task) if run.state == "running" else {}
            step = f"{status.get('step', 0)}/{status.get('total') or run.prepared.steps}" if status else ""
            val = status.get("val")
            table.add_row(run.id, run.state if run.state != "failed" else f"failed: {run.error}", step,
                          f"{val:.4g}" if isinstance(val, float) else "", _clock(run))
        summary = (f"{counts['running']} running, {counts['queued']} queued, {counts['done']} done, "
                   f"{counts['failed']} failed, {skipped} done before")
        return Group(summary, table)


def _clock(run: SweepRun) -> str:
    if run.started is None:
        return ""
    seconds = int((run.ended or time.monotonic()) - run.started)
    return f"{seconds // 60}:{seconds % 60:02d}"
