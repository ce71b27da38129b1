"""One run of a sweep, where a worker runs it (a local process or a Ray task).

It is `benchmarks.runner.run` with ``--resume``: the very record `mvbench run --resume` writes, and an
interrupted run goes on from its last checkpoint. The runner's messages go to a log file, and its
progress (step, latest validation) to a small status file that the sweep's table reads; both sit in
the run's checkpoint folder, beside ``last.pt``, where neither `mvbench report` nor
`scripts/published_records.py` looks for records.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from benchmarks.runner import Interrupted, RunConfig

INTERRUPTED_EXIT = 130  # a local worker stopped by a signal after checkpointing
_WRITE_EVERY = 1.0  # seconds between status writes while training


@dataclass(frozen=True)
class RunTask:
    cfg: RunConfig

    @property
    def log(self) -> Path:
        return self.cfg.checkpoint_dir() / "sweep.log"

    @property
    def status(self) -> Path:
        return self.cfg.checkpoint_dir() / "sweep-status.json"


def read_status(task: RunTask) -> dict[str, Any]:
    try:
        return json.loads(task.status.read_text())
    except (OSError, ValueError):
        return {}


class StatusProgress:
    """The runner's progress hooks (as `benchmarks.progress.TrainProgress`), written to a file."""

    def __init__(self, path: Path) -> None:
        self.path, self.state, self._written = path, {"step": 0, "total": None, "val": None}, 0.0

    def _write(self, force: bool = False) -> None:
        now = time.monotonic()
        if force or now - self._written >= _WRITE_EVERY:
            tmp = self.path.with_name(f".tmp-{self.path.name}")
            tmp.write_text(json.dumps(self.state))
            os.replace(tmp, self.path)
            self._written = now

    def start(self, total: int, done: int) -> None:
        self.state.update(total=total, step=done)
        self._write(force=True)

    def advance(self, losses: dict[str, float]) -> None:  # noqa: ARG002
        self.state["step"] += 1
        self._write()

    def validated(self, step: int, score: float) -> None:
        self.state.update(step=step, val=score)
        self._write(force=True)

    def stop(self) -> None:
        self._write(force=True)

    def failed(self, reason: str) -> None:
        self.state["error"] = reason
        self._write(force=True)


def one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[-1] if text else ''}".rstrip(": ")


def execute(task: RunTask) -> str:
    """Run (or resume) one run; returns its record's path. The Ray task and the local worker."""
    from benchmarks.runner import run

    task.cfg.checkpoint_dir().mkdir(parents=True, exist_ok=True)
    progress = StatusProgress(task.status)
    with open(task.log, "a") as log:
        def say(message: str) -> None:
            print(message, file=log, flush=True)

        try:
            return str(run(task.cfg, resume=True, log=say, progress=progress))
        except BaseException as exc:
            traceback.print_exc(file=log)
            progress.failed(one_line(exc))
            raise


def local_worker(task: RunTask, parent: int) -> None:
    """A local worker process: its output into the run's log, and a stop (with a checkpoint, as on
    SIGTERM) when the sweep that started it is gone, so that no orphan goes on writing."""
    task.cfg.checkpoint_dir().mkdir(parents=True, exist_ok=True)
    with open(task.log, "a") as log:
        os.dup2(log.fileno(), 1)
        os.dup2(log.fileno(), 2)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    try:
        execute(task)
    except Interrupted:
        sys.exit(INTERRUPTED_EXIT)
    except BaseException:
        sys.exit(1)


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(1.0)
    os.kill(os.getpid(), signal.SIGTERM)
