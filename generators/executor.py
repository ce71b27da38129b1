"""Running shard tasks: in this process, in a local process pool, or on a Ray cluster.

Every executor runs the same top-level function on the same picklable task, one task per shard,
so the bytes of a shard do not depend on where it was made. Results are handed to ``on_done`` in
the calling process as each task finishes, which is where progress is recorded.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, TypeVar

from generators.errors import UsageError

T = TypeVar("T")
R = TypeVar("R")
EXECUTORS = ("local", "ray")
# A worker killed by a native crash (Mesa's llvmpipe has segfaulted in glReadPixels about once in
# 50,000 Distractor frames on a 2 GHz AMD EPYC VM, 2026-12-18) breaks the whole pool: the tasks not
# finished are run again in a new pool, as Ray's max_retries does. Their bytes do not depend on the
# attempt. A task that kills its worker every time stops the run after this many restarts in a row.
MAX_POOL_RESTARTS = 2
_THREAD_VARIABLES = ("LP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def check_executor(executor: str, workers: int | None) -> None:
    if executor not in EXECUTORS:
        raise UsageError(f"unknown executor {executor!r} (choose from: {', '.join(EXECUTORS)})")
    if workers is not None and workers < 1:
        raise UsageError(f"--workers must be at least 1, got {workers}")


def run_tasks(
    fn: Callable[[T], R],
    tasks: Sequence[T],
    on_done: Callable[[R], None],
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
) -> None:
    check_executor(executor, workers)
    if not tasks:
        return
    if executor == "ray":
        _run_ray(fn, tasks, on_done, workers, address)
        return
    workers = min(workers or default_workers(), len(tasks))
    if workers == 1:
        for task in tasks:
            on_done(fn(task))
        return
    remaining = list(range(len(tasks)))
    fruitless = 0  # pools broken since a task last finished
    while remaining:
        unfinished = len(remaining)
        try:
            _run_pool(fn, tasks, remaining, on_done, workers)
        except BrokenProcessPool as exc:
            fruitless = 1 if len(remaining) < unfinished else fruitless + 1
            if fruitless > MAX_POOL_RESTARTS:
                raise RuntimeError(f"worker processes died {fruitless} times in a row without finishing a "
                                   "task; giving up (finished tasks are kept: rerun to go on)") from exc
            print(f"warning: a worker process died ({exc.__class__.__name__}); running the "
                  f"{len(remaining)} unfinished task(s) again in new workers", file=sys.stderr, flush=True)


def _run_pool(fn: Callable[[T], R], tasks: Sequence[T], remaining: list[int],
              on_done: Callable[[R], None], workers: int) -> None:
    """Run ``tasks[i]`` for ``i`` in ``remaining`` in one process pool, removing each index as its
    result is handed to ``on_done``. A dead worker breaks the whole pool (BrokenProcessPool), and
    the indices still in ``remaining`` are what a new pool has to run."""
    # spawn, not fork: renderers and torch hold threads and GL contexts that must not be forked.
    # One shard per core already fills the machine: single-threaded BLAS and llvmpipe in the
    # workers avoid oversubscription (measured: Distractor generation 118 -> 148 images/s).
    with _single_threaded_children(), ProcessPoolExecutor(
            min(workers, len(remaining)), mp_context=multiprocessing.get_context("spawn")) as pool:
        index = {pool.submit(fn, tasks[i]): i for i in remaining}
        pending = set(index)
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    result = future.result()
                    remaining.remove(index[future])
                    on_done(result)
        except BaseException:
            for future in pending:
                future.cancel()
            raise


@contextlib.contextmanager
def _single_threaded_children():
    saved = {k: os.environ.get(k) for k in _THREAD_VARIABLES}
    for key in _THREAD_VARIABLES:
        os.environ.setdefault(key, "1")
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def _run_ray(
    fn: Callable[[Any], Any],
    tasks: Sequence[Any],
    on_done: Callable[[Any], None],
    workers: int | None,
    address: str | None,
) -> None:
    try:
        import ray
    except ImportError as exc:
        raise UsageError("--executor ray needs Ray: pip install 'mvsuite[cluster]'") from exc
    started_here = not ray.is_initialized()
    if started_here:
        kwargs: dict[str, Any] = {"address": address, "include_dashboard": False,
                                  "log_to_driver": False, "configure_logging": False}
        if address is None:
            # A local cluster: workers see this process's import path (editable installs,
            # recipes outside the package); a remote cluster must have mvsuite installed.
            kwargs["num_cpus"] = workers or default_workers()
            path = os.pathsep.join(p for p in sys.path if p)
            kwargs["runtime_env"] = {"env_vars": {"PYTHONPATH": path}}
        try:
            ray.init(**kwargs)
        except ConnectionError as exc:
            raise UsageError(f"cannot connect to the Ray cluster at {address!r}: {exc}") from exc
    try:
        remote = ray.remote(num_cpus=1, max_retries=2)(fn)
        pending = [remote.remote(task) for task in tasks]
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    on_done(ray.get(ref))
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
    finally:
        if started_here:
            ray.shutdown()
