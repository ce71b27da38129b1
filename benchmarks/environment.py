"""Provenance of a run: hardware, device, package versions and the git commit."""

from __future__ import annotations

import os
import platform
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from generators.card import software_versions


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return f"{cores} cores, {cpu}, Python {platform.python_version()}"


def resolve_device(requested: str) -> str:
    """``auto`` (CUDA where there is one, else the CPU), ``cpu``, ``cuda`` or ``cuda:N``."""
    import re

    import torch

    from generators.errors import UsageError

    if requested == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if requested != "cpu" and not re.fullmatch(r"cuda(:\d+)?", requested):
        raise UsageError(f"--device must be auto, cpu, cuda or cuda:N, got {requested!r}")
    if requested.startswith("cuda") and not torch.cuda.is_available():
        raise UsageError(f"--device {requested}: no CUDA device here")
    if requested.startswith("cuda:") and int(requested[5:]) >= torch.cuda.device_count():
        raise UsageError(f"--device {requested}: there are {torch.cuda.device_count()} CUDA devices")
    return requested


def cpu_flags() -> set[str]:
    """The CPU's feature flags (``/proc/cpuinfo``; empty where it cannot be read)."""
    try:
        with open("/proc/cpuinfo") as f:
            return set(next(line.split(":", 1)[1].split() for line in f if line.startswith("flags")))
    except (OSError, StopIteration):
        return set()


def native_bf16(device: str) -> bool:
    """Whether ``device`` computes bfloat16 natively: AVX512-BF16 or AMX on a CPU (elsewhere oneDNN
    emulates it, slower than float32), bf16 support on a CUDA device."""
    import torch

    if device.startswith("cuda"):
        return torch.cuda.is_bf16_supported()
    return bool({"avx512_bf16", "amx_bf16"} & cpu_flags())


def runs_bf16(device: str) -> bool:
    """Whether torch has bfloat16 kernels for ``device`` at all (native or emulated)."""
    import torch

    if device.startswith("cuda"):
        return torch.cuda.is_bf16_supported()
    return torch.ops.mkldnn._is_mkldnn_bf16_supported()


@contextmanager
def torch_threads(threads: int | None) -> Iterator[int]:
    """torch's CPU threads set to ``threads`` (None: left as they are) inside, restored after;
    yields the number in effect."""
    import torch

    previous = torch.get_num_threads()
    if threads is not None:
        torch.set_num_threads(threads)
    try:
        yield torch.get_num_threads()
    finally:
        torch.set_num_threads(previous)


def resolve_precision(requested: str, device: str) -> str:
    """``fp32`` or ``bf16`` for ``--precision`` (``auto``: bf16 only where it is native); a precision
    the device cannot run at all is a usage error."""
    from generators.errors import UsageError

    if requested == "auto":
        return "bf16" if native_bf16(device) else "fp32"
    if requested not in ("fp32", "bf16"):
        raise UsageError(f"--precision must be fp32, bf16 or auto, got {requested!r}")
    if requested == "bf16" and not runs_bf16(device):
        raise UsageError(f"--precision bf16: {device} has no bfloat16 support in torch; use fp32")
    return requested


def device_name(device: str) -> str:
    import torch

    if device.startswith("cuda"):
        return f"{device} ({torch.cuda.get_device_name(torch.device(device))})"
    return device


def git_commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent, capture_output=True,
                             text=True, timeout=5)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def versions() -> dict[str, str]:
    import torch

    return {**software_versions(), "torch": torch.__version__}
