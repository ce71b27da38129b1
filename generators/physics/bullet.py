"""A pybullet client in DIRECT mode, connected without the C library's console chatter."""

from __future__ import annotations

import contextlib
import os
import sys


@contextlib.contextmanager
def _quiet_stdout():
    """Silence file descriptor 1 (C-level prints) for the duration."""
    sys.stdout.flush()
    fd = 1  # the process's stdout, whatever Python-level wrapper sys.stdout is
    saved, devnull = os.dup(fd), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)


def direct_client():
    """A `pybullet_utils.bullet_client.BulletClient` in DIRECT mode (pybullet prints "argv[0]=" on
    every connect; that goes nowhere)."""
    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    with _quiet_stdout():
        return BulletClient(pybullet.DIRECT)
