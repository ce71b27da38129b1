"""The base segmentor, trained once and reused: cached by its own fingerprint under
``$MVSUITE_HOME/segmentors/<fingerprint>.pt``.

The fingerprint is the sha256 of what determines the trained weights: the training data (the
dataset's fingerprint), the seed, the steps, the images per step, the method's segmentor
hyperparameters (``SEGMENTOR_HPARAMS``) and the segmentor's version (it trains in float32 whatever
``--precision`` says, so precision is not part of it). Every run of a method
with those (SA6D and each of its ablations) loads it instead of training again; the first run that
trains it stores the weights it selected on ``val_ic``, and beside them ``<fingerprint>.json`` with the
step they were selected at (``selected_step``), which the records of the runs that load it carry.
Files load with ``weights_only=True``.

A run that trains a segmentor holds ``<fingerprint>.lock`` (`TrainingLock`, an advisory ``flock``)
until it has stored it, so that a second run of the same segmentor (a sweep's ablation beside its
full method) waits and loads it instead of training it twice; the kernel drops the lock of a run
that dies, and the waiting run then trains it itself.
"""

from __future__ import annotations

import fcntl
import hashlib
import io
import json
import os
from pathlib import Path
from typing import Any

import torch

from generators.cli_support import mvsuite_home
from leaderboard.files import write_atomic

SEGMENTOR_VERSION = "0.1.0"  # bump when the network or its loss changes
SEGMENTOR_HPARAMS = ("width", "dim", "scale", "lr")


def fingerprint(dataset_fingerprint: str, seed: int, steps: int, images: int, hparams: dict[str, Any]
                ) -> str:
    spec = {"dataset": dataset_fingerprint, "seed": seed, "steps": steps, "images": images,
            "version": SEGMENTOR_VERSION, "hparams": {k: hparams[k] for k in SEGMENTOR_HPARAMS}}
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()


def path(key: str) -> Path:
    return mvsuite_home() / "segmentors" / f"{key}.pt"


def load(key: str) -> dict[str, torch.Tensor] | None:
    file = path(key)
    return torch.load(file, weights_only=True) if file.exists() else None


def selected_step(key: str) -> int | None:
    """The training step the cached weights were selected at (None for a file cached without it)."""
    file = path(key).with_suffix(".json")
    return json.loads(file.read_text())["selected_step"] if file.exists() else None


def store(key: str, state: dict[str, torch.Tensor], step: int | None = None) -> None:
    """Atomically (temporary name, rename): a concurrent run sees the whole file or none; the
    step's file first, so that a run that finds the weights finds it too."""
    file = path(key)
    file.parent.mkdir(parents=True, exist_ok=True)
    if step is not None:
        write_atomic(file.with_suffix(".json"), json.dumps({"selected_step": step}))
    weights = io.BytesIO()
    torch.save({k: v.detach().cpu() for k, v in state.items()}, weights)
    write_atomic(file, weights.getvalue())


class TrainingLock:
    """The exclusive right to train segmentor ``key``: `acquire` returns at once when no other
    process holds it, else after ``waiting()`` is called once and the holder is gone."""

    def __init__(self, key: str) -> None:
        self.file = path(key).with_suffix(".lock")
        self.fd: int | None = None

    def acquire(self, waiting=lambda: None) -> None:
        self.file.parent.mkdir(parents=True, exist_ok=True)
        self.fd = os.open(self.file, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            waiting()
            fcntl.flock(self.fd, fcntl.LOCK_EX)

    def release(self) -> None:
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None
