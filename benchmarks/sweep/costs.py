"""What a run costs, for `mvbench sweep --dry-run`: figures measured on 2-core VMs (benchmarks/PERF.md).

Each entry is (method, dataset, preset) -> seconds per training step (its validations included),
seconds of the final evaluation, and how many of the machine's 2 cores the run had when it was
measured (2: alone on the machine; 1: two runs side by side). They are fp32 figures but the pose
ones (bf16, as the chapter-4 spec runs them); bf16 runs faster where the CPU has it natively
(PERF.md, #32), study flags (DA, MR) cost up to 1.4x more, and the same run moves by +-25 % with
the VM: an estimate, not a promise.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Cost:
    step_seconds: float
    eval_seconds: float
    cores: float  # of the 2 the run had when measured (0.5: four runs sharing them)
    # the steps train a model cached by (method, dataset, preset, seed) and shared by the runs of
    # that key (SA6D's base segmentor): only the first of them pays for them
    shared_training: bool = False

    def seconds(self, steps: int, start: int = 0) -> float:
        """Wall time of the run from step ``start``, as measured."""
        return (steps - start) * self.step_seconds + self.eval_seconds

    def core_seconds(self, steps: int, start: int = 0) -> float:
        return self.seconds(steps, start) * self.cores


_POSE = ("gaml", "vanilla-ml", "ffb6d-lite")
COSTS: dict[tuple[str, str, str], Cost] = {
    # PERF.md "Chapter-3 runs on the AMD EPYC VM" (2026-12-18..20, Zen 4 VM, sessions 12-14): quiet
    # seed-2 runs, one at a time on both cores ("seconds per step" with validations, "evaluation").
    ("cnp", "distractor", "small"): Cost(0.97, 31, 2),  # 0.96-0.98 (mean, max, max+FCL, + DA)
    ("maml", "distractor", "small"): Cost(1.49, 48, 2),  # maml (head) + DA, seed 2
    ("cnp", "shapenet1d", "small"): Cost(0.80, 26, 2),  # 0.69-0.88 without DA, 0.78-0.82 with
    ("maml", "shapenet1d", "small"): Cost(1.32, 45, 2),  # 1.30 without DA, 1.33 with
    ("cnp", "shapenet2d", "small"): Cost(0.24, 10, 2),  # 0.23 (CA), 0.25 (CA + DR)
    ("maml", "shapenet2d", "small"): Cost(0.29, 20, 2),  # 0.25 (head), 0.32 (head + DR)
    ("cnp", "pascal1d", "small"): Cost(1.03, 4, 2),  # 0.85 (mean), 1.21 (mean + MR)
    ("maml", "pascal1d", "small"): Cost(1.52, 11, 2),  # 1.54 (head), 1.49 (head + MR)
    # The chapter-4 runs (PERF.md "Chapter 4 on MCMS 3.0.0", 2026-12-21, Zen 5 VM): 8,000 steps in
    # 1,150-1,732 s of training, two runs side by side, with the pose decode cache, in bf16 (the
    # chapter-4 spec's precision on this CPU; fp32 takes about 1.5x); 7-8 s of final evaluation.
    **{(m, d, "small"): Cost(s, 8, 1) for m, s in (("gaml", 0.21), ("vanilla-ml", 0.22), ("ffb6d-lite", 0.14))
       for d in ("mcms-occlusion", "mcms-pbr")},
    # The chapter-7 grid's seed-0 runs (PERF.md "Session 18 grids", 2026-12-21, Zen 5 VM): four
    # single-threaded runs on the 2 cores (two grasp runs beside two chapter-3 runs), fp32; the
    # evaluation holds the closed loop (3,000 executed grasps on Letters, 2,640 on Bottles).
    **{(m, d, "small"): Cost(s, e, 0.5) for m, d, s, e in (
        ("condex", "letters", 0.159, 184), ("dexnet", "letters", 0.184, 172), ("igml", "letters", 0.281, 253),
        ("random", "letters", 0.0, 151), ("condex", "bottles", 0.184, 133), ("dexnet", "bottles", 0.149, 110),
        ("igml", "bottles", 0.226, 153), ("random", "bottles", 0.0, 84),
        ("dexnet-homogeneous", "letters-homogeneous", 0.148, 177),
        ("dexnet-homogeneous", "bottles-homogeneous", 0.146, 118))},
    # The chapter-5 grid's seed-0 runs (PERF.md "Few-shot pose on the test80 sets", 2026-12-24/25, Zen 5
    # VM): two single-threaded sweeps side by side, one per set; the base segmentor's 6,000 steps in
    # 1,568-1,714 s, the evaluation of a configuration 18-934 s (207-217 s for the default 20 random
    # references; 64 references take 4-5x, the true masks a tenth); gen6d-like learns nothing.
    **{("sa6d", d, "small"): Cost(0.27, 210, 1, shared_training=True)
       for d in ("fewshot-pbr", "fewshot-occlusion")},
    **{("gen6d-like", d, "small"): Cost(0.0, 30, 1) for d in ("fewshot-pbr", "fewshot-occlusion")},
}


def cost_of(method: str, dataset: str, preset: str) -> Cost | None:
    return COSTS.get((method, dataset, preset))
