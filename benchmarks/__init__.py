"""benchmarks."""

from generators import portable  # noqa: F401  (before NumPy loads: see generators/portable.py)
