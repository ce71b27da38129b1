"""The registration of the example method of docs/extending.md."""

from __future__ import annotations


def register(datasets: tuple[str, ...] = ("distractor",)) -> None:
    """Register `kernel-regression` as `benchmarks/registry.py` registers the built-in methods."""
    from benchmarks.registry import METHODS, MethodEntry

    METHODS.register("kernel-regression", MethodEntry(
        "kernel-regression", "docs.examples.method_example:KernelRegression", datasets=datasets,
        smoke={"dim": 8}, steps=500))
