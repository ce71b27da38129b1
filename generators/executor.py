"""Running shard tasks: in this process, in a local process pool, or on a Ray cluster.

Every executor runs the same top-level function on the same picklable task, one task per shard,
so the bytes of a shard do not depend on where it was made. Results are handed to ``on_done`` in
the calling process as each task finishes, which is where progress is recorded.

`check_executor` and `probe_ray` find every mistake in the executor flags before a make writes
anything; a Ray address is probed with a TCP connection of a few seconds, since ``ray.init`` waits
minutes for a cluster that is not there. Ctrl-C stops the local pool at once: its workers ignore
SIGINT, and the calling process, which gets the KeyboardInterrupt, terminates them.
"""

from __future__ import annotations

import contextlib
import importlib.util
import multiprocessing
import os
import signal
import socket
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
MAX_WORKERS = 1024  # processes on one machine; more is a typo, not a plan
RAY_PROBE_SECONDS = 3.0
_THREAD_VARIABLES = ("LP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def check_executor(executor: str, workers: int | None, address: str | None = None) -> None:
    """The executor flags on their own (no connection is made: see `probe_ray`)."""
    if executor not in EXECUTORS:
        raise UsageError(f"unknown executor {executor!r} (choose from: {', '.join(EXECUTORS)})")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= MAX_WORKERS):
        raise UsageError(f"--workers must be in [1, {MAX_WORKERS}], got {workers}")
    if address is not None and executor != "ray":
        raise UsageError("--address is the address of a Ray cluster: it needs --executor ray")
    if executor == "ray":
        if importlib.util.find_spec("ray") is None:
            raise UsageError("--executor ray needs Ray: pip install 'mvsuite[cluster]'")
        if address is not None:
            _ray_endpoint(address)


def _ray_endpoint(address: str) -> tuple[str, int] | None:
    """(host, port) to probe for a Ray address; None for one that starts a local cluster
    (``local``) or that Ray resolves itself (``auto``)."""
    if address in ("local", "auto"):
        return None
    rest = address.removeprefix("ray://")
    host, sep, port = rest.rpartition(":")
    host = host.strip("[]")  # [::1]:6379
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536 or "/" in rest:
        raise UsageError(f"--address {address!r} is not HOST:PORT, ray://HOST:PORT, auto or local")
    return host, int(port)


def probe_ray(address: str | None) -> None:
    """Fail in seconds, as a usage error, when no Ray cluster answers at ``address`` (or at
    $RAY_ADDRESS when no address is given; neither: a local cluster is started, nothing to probe)."""
    address = address if address is not None else os.environ.get("RAY_ADDRESS") or None
    if address is None:
        return
    endpoint = _ray_endpoint(address)
    if address == "auto":
        try:
            from ray._private.services import canonicalize_bootstrap_address  # private: may move
        except ImportError:
            return
        try:
            found = canonicalize_bootstrap_address("auto")
        except ConnectionError as exc:
            raise UsageError(f"no Ray cluster for --address auto ({str(exc).split('.')[0]}); start one "
                             "(ray start --head) or leave out --address") from exc
        endpoint = _ray_endpoint(found) if found else None
    if endpoint is None:
        return
    try:
        socket.create_connection(endpoint, timeout=RAY_PROBE_SECONDS).close()
    except OSError as exc:
        reason = f"no answer in {RAY_PROBE_SECONDS:g} s" if isinstance(exc, TimeoutError) else (
            exc.strerror or str(exc)).lower()
        raise UsageError(f"no Ray cluster at {address} ({reason}); start one (ray start --head) or "
                         "leave out --address") from exc


def run_tasks(
    fn: Callable[[T], R],
    tasks: Sequence[T],
    on_done: Callable[[R], None],
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
) -> None:
    check_executor(executor, workers, address)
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
            min(workers, len(remaining)), mp_context=multiprocessing.get_context("spawn"),
            initializer=_ignore_sigint) as pool:
        index: dict[Any, int] = {}
        pending: set[Any] = set()
        try:
            for i in remaining:  # each submit may start a worker: Ctrl-C may come here, too
                index[pool.submit(fn, tasks[i])] = i
            pending = set(index)
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    result = future.result()
                    remaining.remove(index[future])
                    on_done(result)
        except BaseException:
            # Ctrl-C or a failed task: stop now rather than wait for the running tasks (a Cycles
            # shard takes minutes); what they were writing is a temporary a rerun removes. The
            # pool cancels its queued tasks itself: a future cancelled here could be failed again
            # by the pool when it sees its workers gone (InvalidStateError in its thread).
            processes = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                process.terminate()
            for process in processes:
                process.join()
            raise


def _ignore_sigint() -> None:
    """In a pool worker: Ctrl-C is the calling process's to handle (it terminates the workers), so
    that no worker prints a KeyboardInterrupt traceback of its own."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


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
    import ray

    address = address if address is not None else os.environ.get("RAY_ADDRESS") or None
    started_here = not ray.is_initialized()
    if started_here:
        kwargs: dict[str, Any] = {"address": address, "include_dashboard": False,
                                  "log_to_driver": False, "configure_logging": False}
        if address in (None, "local"):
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
