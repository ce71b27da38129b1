"""Where a sweep's runs execute: local worker processes, or one Ray task per run.

Both start a `benchmarks.sweep.worker.RunTask` and say how each ended: ``("done", record)``,
``("failed", one line)`` or ``("interrupted", one line)``. What to do about a failure (run it again
once) is the sweep's (`benchmarks.sweep.schedule`), the same for both.

Local: one spawned process per run (not a pool: a worker that dies, in a native crash or killed for
memory, takes no other run with it, and each run starts with a clean torch, as `mvbench run` does).
Ray: one task per run with ``num_cpus`` = its torch threads and a GPU where its device is CUDA; a
local cluster is started unless ``--address`` names one. Plain tasks rather than Ray Tune: a run is
already a whole trial with its own checkpoints, selection and record, and the grid is fixed.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
from typing import Any

from benchmarks.sweep.worker import INTERRUPTED_EXIT, RunTask, execute, local_worker, one_line, read_status
from generators.cli_support import HOME_ENV
from generators.errors import UsageError
from generators.executor import default_workers

STOP_SECONDS = 120  # how long a stopped run may take to write its checkpoint
Outcome = tuple[str, str]


class LocalExecutor:
    def __init__(self) -> None:
        self._context = multiprocessing.get_context("spawn")  # torch and renderers must not be forked
        self._tasks: dict[Any, RunTask] = {}

    def start(self, task: RunTask, cpus: int = 1) -> Any:  # noqa: ARG002  (the OS shares the cores)
        process = self._context.Process(target=local_worker, args=(task, os.getpid()), name=task.cfg.method)
        process.start()
        self._tasks[process] = task
        return process

    def wait(self, handles: list[Any], timeout: float) -> list[tuple[Any, Outcome]]:
        ready = multiprocessing.connection.wait([p.sentinel for p in handles], timeout)
        out = []
        for process in (p for p in handles if p.sentinel in ready):
            process.join()
            task = self._tasks.pop(process)
            code = process.exitcode
            if code == 0 and task.cfg.record_path().exists():
                out.append((process, ("done", str(task.cfg.record_path()))))
            elif code == INTERRUPTED_EXIT:
                out.append((process, ("interrupted", "stopped by a signal after a checkpoint")))
            else:
                died = f"worker died ({_exit_reason(code)})"
                out.append((process, ("failed", read_status(task).get("error") or died)))
        return out

    def stop(self, handles: list[Any]) -> None:
        """SIGTERM: each run checkpoints (as `mvbench run` does) and its worker exits."""
        for process in handles:
            if process.is_alive():
                os.kill(process.pid, signal.SIGTERM)
        for process in handles:
            process.join(STOP_SECONDS)
            if process.is_alive():
                process.kill()
                process.join()

    def close(self) -> None:
        pass


def _exit_reason(code: int | None) -> str:
    if code is not None and code < 0:
        return f"signal {signal.Signals(-code).name}"
    return f"exit status {code}"


class RayExecutor:
    def __init__(self, address: str | None) -> None:
        import ray

        self._ray = ray
        address = address if address is not None else os.environ.get("RAY_ADDRESS") or None
        self._started_here = not ray.is_initialized()
        if self._started_here:
            kwargs: dict[str, Any] = {"address": address, "include_dashboard": False,
                                      "log_to_driver": False, "configure_logging": False}
            if address in (None, "local"):
                # A local cluster: workers see this process's import path and dataset home; on a
                # multi-machine cluster mvsuite is installed on every node and paths are shared.
                env = {"PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
                if os.environ.get(HOME_ENV):
                    env[HOME_ENV] = os.environ[HOME_ENV]
                kwargs.update(num_cpus=default_workers(), runtime_env={"env_vars": env})
            try:
                ray.init(**kwargs)
            except ConnectionError as exc:
                raise UsageError(f"cannot connect to the Ray cluster at {address!r}: {exc}") from exc
        self._remote = ray.remote(max_retries=0)(execute)  # the sweep retries, as it does locally
        self._tasks: dict[Any, RunTask] = {}

    def cpus(self) -> int:
        """The cluster's CPUs now."""
        return int(self._ray.cluster_resources().get("CPU", 1))

    def start(self, task: RunTask, cpus: int = 1) -> Any:
        gpus = 1 if task.cfg.device.startswith("cuda") else 0
        ref = self._remote.options(num_cpus=cpus, num_gpus=gpus).remote(task)
        self._tasks[ref] = task
        return ref

    def wait(self, handles: list[Any], timeout: float) -> list[tuple[Any, Outcome]]:
        ready, _ = self._ray.wait(handles, num_returns=len(handles), timeout=timeout)
        out = []
        for ref in ready:
            task = self._tasks.pop(ref)
            try:
                out.append((ref, ("done", self._ray.get(ref))))
            except Exception as exc:  # noqa: BLE001  (RayTaskError, WorkerCrashedError, ...)
                cause = getattr(exc, "cause", None)
                reason = read_status(task).get("error") or one_line(cause or exc)
                kind = "interrupted" if type(cause).__name__ == "Interrupted" else "failed"
                out.append((ref, (kind, reason)))
        return out

    def stop(self, handles: list[Any]) -> None:
        """Cancel: KeyboardInterrupt in each task, which the runner checkpoints like SIGINT."""
        for ref in handles:
            self._ray.cancel(ref)
        self._ray.wait(handles, num_returns=len(handles), timeout=STOP_SECONDS)

    def close(self) -> None:
        if self._started_here:
            self._ray.shutdown()
