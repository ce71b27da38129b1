"""benchmarks/perf."""
