"""Running a sweep's runs on an executor: in order, a few at a time, each failure run again once.

A run that fails (its worker died, or the run raised) is put back at the head of the queue and
resumes from its last checkpoint; one that fails twice is reported and the others go on. Ctrl-C or
SIGTERM stops the running ones, each with a checkpoint, and the sweep: rerunning it goes on.
"""

from __future__ import annotations

import signal
import time
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from benchmarks.runner import Interrupted, Prepared
from benchmarks.sweep.table import LiveTable
from benchmarks.sweep.worker import RunTask

ATTEMPTS = 2  # a run is tried at most this many times in one sweep
_POLL = 0.5  # seconds between looks at the running runs


@dataclass
class SweepRun:
    id: str  # <variant>/<dataset>-<preset>/seed-<n>
    prepared: Prepared
    state: str = "queued"  # queued | running | done | failed | skipped (record there) | published
    attempts: int = 0
    error: str | None = None
    started: float | None = None
    ended: float | None = None

    @property
    def task(self) -> RunTask:
        return RunTask(self.prepared.cfg)

    @property
    def cpus(self) -> int:
        return self.prepared.threads or 1


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    def handler(signum, frame):  # noqa: ARG001
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_all(runs: list[SweepRun], executor, capacity: int, view: LiveTable) -> None:
    """Run every queued run of ``runs``; raises `Interrupted` after stopping them on a signal."""
    queue = deque(r for r in runs if r.state == "queued")
    running: dict[object, SweepRun] = {}
    try:
        with _sigterm_as_interrupt():
            while queue or running:
                while queue and len(running) < capacity:
                    run = queue.popleft()
                    run.attempts, run.state, run.ended = run.attempts + 1, "running", None
                    run.started = time.monotonic()
                    running[executor.start(run.task, run.cpus)] = run
                    view.event(run, f"started (attempt {run.attempts})" if run.attempts > 1 else "started")
                for handle, (outcome, detail) in executor.wait(list(running), _POLL):
                    run = running.pop(handle)
                    run.ended = time.monotonic()
                    if outcome == "done":
                        run.state = "done"
                        view.event(run, "done")
                    elif run.attempts < ATTEMPTS:
                        run.state, run.error = "queued", detail
                        queue.appendleft(run)
                        view.event(run, f"{outcome}: {detail}; running it again")
                    else:
                        run.state, run.error = "failed", detail
                        view.event(run, f"failed twice: {detail}")
                view.refresh()
    except KeyboardInterrupt:
        executor.stop(list(running))
        for run in running.values():
            run.state = "queued"
        raise Interrupted(f"stopped; {len(running)} running run(s) checkpointed (rerun the sweep to go on)"
                          ) from None
