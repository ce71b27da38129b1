"""The segmentor cache: the selected step stored beside the weights, and the training lock (a second
run of the same segmentor waits for the first and finds it stored; a holder that dies without storing
lets the waiting run go on and train it)."""

from __future__ import annotations

import multiprocessing
import os
import time

import torch

from benchmarks.fewshot import segmentor_cache

KEY = "f" * 64


def _hold(home: str, held, store: bool) -> None:
    os.environ["MVSUITE_HOME"] = home
    lock = segmentor_cache.TrainingLock(KEY)
    lock.acquire()
    held.set()
    time.sleep(0.5)
    if store:
        segmentor_cache.store(KEY, {"w": torch.ones(2)})
        lock.release()
    os._exit(0)  # noqa: SLF001  (a run that dies: the kernel drops its lock)


def _wait_for(tmp_path, monkeypatch, store: bool) -> list[str]:
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path))
    context = multiprocessing.get_context("fork")
    held = context.Event()
    child = context.Process(target=_hold, args=(str(tmp_path), held, store))
    child.start()
    assert held.wait(10)
    calls: list[str] = []
    lock = segmentor_cache.TrainingLock(KEY)
    lock.acquire(lambda: calls.append("waiting"))
    child.join(10)
    lock.release()
    return calls


def test_a_second_run_waits_for_the_first_and_finds_it_stored(tmp_path, monkeypatch):
    assert _wait_for(tmp_path, monkeypatch, store=True) == ["waiting"]
    assert torch.equal(segmentor_cache.load(KEY)["w"], torch.ones(2))


def test_a_holder_that_dies_without_storing_releases_the_lock(tmp_path, monkeypatch):
    assert _wait_for(tmp_path, monkeypatch, store=False) == ["waiting"]
    assert segmentor_cache.load(KEY) is None
    lock = segmentor_cache.TrainingLock(KEY)
    lock.acquire(lambda: (_ for _ in ()).throw(AssertionError("nobody holds it now")))
    lock.release()


def test_the_selected_step_is_stored_beside_the_weights(tmp_path, monkeypatch):
    monkeypatch.setenv("MVSUITE_HOME", str(tmp_path))
    segmentor_cache.store(KEY, {"w": torch.ones(2)})
    assert segmentor_cache.selected_step(KEY) is None  # cached without it: unknown, not 0
    segmentor_cache.store(KEY, {"w": torch.ones(2)}, step=2400)
    assert segmentor_cache.selected_step(KEY) == 2400
    assert sorted(p.name for p in (tmp_path / "segmentors").iterdir()) == [f"{KEY}.json", f"{KEY}.pt"]
