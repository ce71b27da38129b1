"""CPU settings under which a dataset's bytes are the same on every x86-64 machine with AVX2 and FMA.

NumPy and its OpenBLAS pick their kernels from the CPU they run on, and the kernels do not round
alike: OpenBLAS's for an AVX-512 Xeon, an AMD EPYC (Zen) or an old SSE3 machine sum a product in
different orders, and NumPy's AVX-512 builds of float64 sin, cos, exp and log (SVML) differ from the
C library's in the last bit. A last bit in a vertex or a label is enough to change a shard's
checksum, so the same recipe and seed gave one fingerprint on the Xeons the pins were made on and
another on an EPYC (measured: Pascal1D tiny's fingerprint changes with OpenBLAS's kernels alone).

Before NumPy is first imported, this module chooses the same kernels everywhere: OpenBLAS's
Haswell kernels (AVX2 + FMA; what OpenBLAS itself runs on Zen) and NumPy without its AVX-512
paths. Both are environment variables that NumPy and OpenBLAS read when they load, so they also
reach worker processes. A variable the user has set is left alone. On a CPU without AVX2 and FMA,
or not x86-64, nothing is set and fingerprints may differ from the pins (`warning`). llvmpipe,
the raster backend, rendered the tiny sets to the same bytes with SSE4.1, AVX2 and 128-bit vectors,
so it needs no setting.
"""

from __future__ import annotations

import functools
import os
import platform
import sys

OPENBLAS_KERNELS = "Haswell"
# The AVX-512 targets NumPy 1.26's wheels dispatch to (naming others is an ImportWarning).
NUMPY_DISABLED = "AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL"


@functools.cache
def _cpu_flags() -> frozenset[str]:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return frozenset(line.split(":", 1)[1].split())
    except OSError:
        pass
    return frozenset()


def supported() -> bool:
    """Whether this machine can run the common kernels (x86-64 Linux with AVX2 and FMA)."""
    return platform.machine() in ("x86_64", "AMD64") and {"avx2", "fma"} <= _cpu_flags()


def apply() -> bool:
    """Set the variables (unless set already) if NumPy is not loaded yet; True if they are in effect."""
    if not supported():
        return False
    if "numpy" not in sys.modules:
        os.environ.setdefault("OPENBLAS_CORETYPE", OPENBLAS_KERNELS)
        os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", NUMPY_DISABLED)
    return in_effect()


def in_effect() -> bool:
    """Whether the loaded NumPy runs without AVX-512 and its OpenBLAS on the common kernels."""
    if not supported():
        return False
    if "numpy" not in sys.modules:
        return (os.environ.get("OPENBLAS_CORETYPE") == OPENBLAS_KERNELS
                and "AVX512F" in os.environ.get("NPY_DISABLE_CPU_FEATURES", "").split())
    from numpy.core._multiarray_umath import __cpu_features__

    # Only the dispatch targets count: NPY_DISABLE_CPU_FEATURES turns them off, while the single
    # AVX-512 extensions (VL, BW, DQ, ...) stay reported as present on a CPU that has them.
    if any(__cpu_features__.get(name) for name in NUMPY_DISABLED.split()):
        return False
    return os.environ.get("OPENBLAS_CORETYPE", "").lower() == OPENBLAS_KERNELS.lower()


def warning() -> str | None:
    """One line for a dataset's maker when its bytes may not match the pins made elsewhere."""
    if in_effect():
        return None
    if not supported():
        return ("this CPU is not x86-64 with AVX2 and FMA: NumPy and OpenBLAS round differently here, "
                "so fingerprints may differ from the registry's pins")
    return ("NumPy was imported before generators (or OPENBLAS_CORETYPE / NPY_DISABLE_CPU_FEATURES were "
            f"set otherwise), so it does not run the common kernels: fingerprints may differ from the "
            f"pins; import generators first, or set OPENBLAS_CORETYPE={OPENBLAS_KERNELS} and "
            "NPY_DISABLE_CPU_FEATURES to disable AVX-512")


apply()
