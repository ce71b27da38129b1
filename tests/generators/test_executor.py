"""The local process pool survives a worker that dies (a native crash) and gives up on one that
always does."""

import os
import signal
from pathlib import Path

import pytest

from generators.executor import MAX_POOL_RESTARTS, run_tasks


def _square_or_die(task: tuple[str, int, int]) -> int:
    """``value`` squared, but the worker kills itself (as a segfault would) the first ``deaths``
    times it is given the task; a file per attempt counts them across processes."""
    folder, value, deaths = task
    attempts = Path(folder) / str(value)
    attempts.mkdir(exist_ok=True)
    attempt = len(list(attempts.iterdir()))
    (attempts / str(attempt)).touch()
    if attempt < deaths:
        os.kill(os.getpid(), signal.SIGKILL)
    return value * value


def _attempts(folder: Path, value: int) -> int:
    return len(list((folder / str(value)).iterdir()))


def test_a_dead_worker_costs_only_a_retry_of_the_unfinished_tasks(tmp_path, capfd):
    tasks = [(str(tmp_path), v, 1 if v == 3 else 0) for v in range(6)]
    results: list[int] = []
    run_tasks(_square_or_die, tasks, results.append, workers=2)
    assert sorted(results) == [v * v for v in range(6)]  # each result handed over exactly once
    assert _attempts(tmp_path, 3) == 2
    assert "a worker process died" in capfd.readouterr().err


def test_tasks_that_always_kill_their_worker_stop_the_run(tmp_path):
    tasks = [(str(tmp_path), v, 99) for v in range(2)]
    results: list[int] = []
    with pytest.raises(RuntimeError, match=f"died {MAX_POOL_RESTARTS + 1} times in a row"):
        run_tasks(_square_or_die, tasks, results.append, workers=2)
    assert results == []
    # one pool per try, and each try ran at least the task whose death broke its pool
    attempts = [_attempts(tmp_path, v) if (tmp_path / str(v)).exists() else 0 for v in range(2)]
    assert max(attempts) <= MAX_POOL_RESTARTS + 1 <= sum(attempts)
