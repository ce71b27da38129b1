"""The performance suite behind ``mvbench perf``: each case measures and returns figures.

A case is a function ``run(quick: bool) -> list[Figure]`` registered below by name (imported on
first use). Figures go in benchmarks/PERF.md with the command, the machine and the date; tests
never assert timings.
"""

from __future__ import annotations

from dataclasses import dataclass

from generators.registry import Registry


@dataclass(frozen=True)
class Figure:
    case: str
    name: str
    value: float
    unit: str
    target: str = ""  # the target, e.g. "< 20 ms median"

    def row(self) -> str:
        return f"| {self.case} | {self.name} | {self.value:.4g} {self.unit} | {self.target or '-'} |"


CASES: Registry = Registry("perf case")
CASES.register("shards", "benchmarks.perf.shards:run")
CASES.register("metrics", "benchmarks.perf.metrics:run")
CASES.register("episodes", "benchmarks.perf.episodes:run")
CASES.register("assets", "benchmarks.perf.assets:run")
CASES.register("render", "benchmarks.perf.render:run")
CASES.register("generate", "benchmarks.perf.generate:run")
CASES.register("training", "benchmarks.perf.training:run")
CASES.register("time-to-accuracy", "benchmarks.perf.time_to_accuracy:run")
CASES.register("grasping", "benchmarks.perf.grasping:run")
CASES.register("grasp-methods", "benchmarks.perf.grasp_methods:run")
CASES.register("discovery", "benchmarks.perf.discovery:run")
CASES.register("slots", "benchmarks.perf.slots:run")
CASES.register("maml", "benchmarks.perf.maml:run")
CASES.register("grid", "benchmarks.perf.grid:run")
CASES.register("mcms", "benchmarks.perf.mcms:run")
CASES.register("pose", "benchmarks.perf.pose:run")
