"""What can be benchmarked: datasets (with pinned fingerprints) and methods (with defaults).

A benchmark dataset is a recipe (and variant) at a preset, the columns an episode reads, its
metrics and headline, and the fingerprint each preset must reproduce: generation is deterministic,
so a changed fingerprint means a changed recipe, which must bump the recipe version and the pinned
value on purpose. Methods are lazy ``"module:attr"`` references, so ``mvbench list`` imports no
torch.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from generators.registry import Registry


@dataclass(frozen=True)
class BenchmarkDataset:
    name: str
    recipe: str  # a name in generators.datasets.RECIPES, or "module:Class"
    inputs: tuple[str, ...]  # image columns fed to the model
    label: str  # the label column
    label_kind: str  # vector | angle | quaternion | binary (see baselines.api.TaskSpec)
    metrics: tuple[str, ...]  # names in benchmarks.metrics.METRICS
    headline: str
    fingerprints: dict[str, str] = field(default_factory=dict)  # preset -> pinned fingerprint
    config: dict[str, Any] = field(default_factory=dict)  # recipe fields beyond the preset
    label_period: float | None = None
    task_key: tuple[str, ...] = ("category", "object")  # a task is one object
    context_range: tuple[int, int] = (2, 15)  # K is drawn from this range per training batch
    eval_context: int = 10  # K of the fixed evaluation episodes
    targets: int = 15  # target samples per task
    # regression: the independent draws of contexts and targets each test task is scored on (in the
    # tests and the context-size curve), so that a split of few tasks (ShapeNet1D's test_cc has 6) is
    # not read off one draw; validation (model selection) scores one
    eval_draws: int = 1
    tasks_per_batch: int = 10
    seed: int = 0  # the dataset seed behind the pinned fingerprints
    kind: str = "regression"  # a name in benchmarks.task.TASKS: regression | pose
    options: dict[str, Any] = field(default_factory=dict)  # the kind's own entries (e.g. PoseOptions)
    # breaks ties of the headline in model selection on val_ic (pose: ADD(-S)-0.1d is 0 for every
    # checkpoint until rotations are learnt, and the first would win every tie)
    tiebreak: str | None = None


@dataclass(frozen=True)
class MethodEntry:
    name: str
    ref: str  # "module:Class", a baselines.api.Method subclass
    datasets: tuple[str, ...]  # the benchmark datasets it is run on
    kinds: tuple[str, ...] = ()  # and every benchmark dataset of these task kinds
    defaults: dict[str, dict[str, Any]] = field(default_factory=dict)  # dataset -> hyperparameters
    smoke: dict[str, Any] = field(default_factory=dict)  # hyperparameters of the few-step test
    steps: int = 1000  # default training steps
    preset_steps: dict[str, int] = field(default_factory=dict)  # preset -> steps, where not `steps`
    default_datasets: tuple[str, ...] = ()  # what `mvbench run` trains on without --dataset (empty: all)


DATASETS: Registry[BenchmarkDataset] = Registry("benchmark dataset")
METHODS: Registry[MethodEntry] = Registry("method")

TAU = 2 * 3.141592653589793

# The thesis' image-regression benchmarks (chapter 3). Fingerprints are of seed 0 on the pinned
# software (requirements/constraints.txt) under `generators.portable`'s CPU settings (made on an AMD
# EPYC); a recipe change bumps its version and these on purpose. eval_draws gives
# each test split at least 60 (task, draw) episodes: Distractor's have 100 and 200 tasks, ShapeNet1D's
# and ShapeNet2D's test_cc 6 (one draw's score there moves by 4.7 deg from draw to draw for CNP (CA)
# on ShapeNet1D), Pascal1D's test_ic 3.
DATASETS.register("distractor", BenchmarkDataset(
    "distractor", "distractor", inputs=("image",), label="centre", label_kind="vector",
    metrics=("pixel_err",), headline="pixel_err",
    fingerprints={"tiny": "929aa4c7b3b99ec1e9ef7606411ade293eea3d7add9bbf641142b92a3a0971c1",
                  "small": "002f66ba7b5ae5e52045d106414f31bf78f60560c22b81d2f43fc48128fabdcc"}))
DATASETS.register("shapenet1d", BenchmarkDataset(
    "shapenet1d", "shapenet1d", inputs=("image",), label="azimuth", label_kind="angle", label_period=TAU,
    metrics=("angular_err_deg", "cos_sin_loss"), headline="angular_err_deg",
    eval_draws=10,
    fingerprints={"tiny": "8f2fa7d0020acecce620b84a2852b397ccdf5c5ac43fca3e78ce4f1f6a33b2a7",
                  "small": "d71d28eed431bc53004f309c52f1550adaf4db0175ee7c8ac7ea5e194f24f2b7"}))
DATASETS.register("shapenet2d", BenchmarkDataset(
    "shapenet2d", "shapenet2d", inputs=("image",), label="quaternion", label_kind="quaternion",
    metrics=("quat_loss",), headline="quat_loss",
    eval_draws=10,
    fingerprints={"tiny": "e71de5b102d592c4da954df727fc6cfb8bab688d50000928bb60345b0e5a59c6",
                  "small": "752946dc6c5f5466384f06b296ad23f57ec88fb504966bf264561563d38182b7"}))
DATASETS.register("pascal1d", BenchmarkDataset(
    "pascal1d", "pascal1d", inputs=("image",), label="azimuth_norm", label_kind="vector",
    metrics=("mse",), headline="mse",
    eval_draws=20,
    fingerprints={"tiny": "66b11ebc8e616966fd648ea0083e0c4bf0625a51d60f2dcef3dc2608826c7c61",
                  "small": "c6cfc99769d00b5947becfe05a9e603dd0f30dad8d0913b0f7ef25a79f1393fe"}))
# The 6D-pose benchmarks (chapter 4) on MCMS: a task is one queried object; 2-8 of its 12 images of a
# training batch are the context (Sec. 4.5.3), evaluation uses 4. The thesis samples 18 objects per
# iteration; 4 here, for a CPU (see benchmarks/PERF.md).
POSE_METRICS = ("add", "add_s", "add_or_add_s", "add_acc_0.1", "add_s_acc_0.1", "add_or_add_s_acc_0.1",
                "kp_l1")
_MCMS_TINY = {"occlusion": "337bde793157a9137f728c8e0c32851e20d145bb1952ec052fd6b4f7a95837c0",
              "pbr": "bf366556963b98380db3973e293ef1d68bb183fddc25a13c57a3b76f93b91e74",
              "toy": "ea62160775925cd04b539e4fc1a06e91886dcf0074b696d888957af31ec2eaf2"}
# The data of the published chapter-4 records (leaderboard/results), made by an earlier MCMS version
# on an Intel Xeon: today's code cannot make these bytes again. The pins move when the 21 runs are
# made again on today's data (scripts/reproduce_chapter4.sh: about 3 hours on a 2-core EPYC VM).
_MCMS_SMALL = {"occlusion": {"small": "ad51b20e32502c2cf0838ed25fc75e1d926869a74e2371d0a1998812cbf6cba9"},
               "pbr": {"small": "1295df255f8435b876535040deb48554d1136dd43d279853c98bb252637580ec"}}
for _variant, _config in (("occlusion", {"occlusion": 0.2}), ("pbr", {"variant": "pbr"}),
                          ("toy", {"variant": "toy"})):
    DATASETS.register(f"mcms-{_variant}", BenchmarkDataset(
        f"mcms-{_variant}", "mcms", inputs=("image", "depth"), label="R", label_kind="vector",
        metrics=POSE_METRICS, headline="add_or_add_s_acc_0.1", tiebreak="add_or_add_s", config=_config,
        kind="pose",
        context_range=(2, 8), eval_context=4, tasks_per_batch=4, options={"input_size": (128, 96)},
        fingerprints={"tiny": _MCMS_TINY[_variant], **_MCMS_SMALL.get(_variant, {})}))
METHODS.register("context-mean", MethodEntry(
    "context-mean", "baselines.context_mean:ContextMean", datasets=(), kinds=("regression",), steps=1))
IMAGE_REGRESSION = ("distractor", "shapenet1d", "shapenet2d", "pascal1d")
# Distractor's target is a position: its encoders keep the whole 8 x 8 map of a 128 px image (pool=8)
# where the pose sets average it to 2 x 2, which cannot see an object move within a quarter of the
# image (tests/baselines/test_encoders.py).
METHODS.register("cnp", MethodEntry(
    "cnp", "baselines.cnp:CNP", datasets=IMAGE_REGRESSION,
    defaults={"distractor": {"label_scale": "image", "pool": 8},  # pixels -> [0, 1]
              "pascal1d": {"label_scale": 10.0},  # azimuth_norm in [0, 10)
              "shapenet1d": {"temperature": 0.07},  # the thesis' best FCL temperatures
              "shapenet2d": {"temperature": 0.007}},
    smoke={"dim": 32, "width": 8, "label_embedding": 8, "heads": 2, "fcl_weight": 0.5},
    steps=500))
# MAML adapts only its head by default here: full second-order MAML at 128x128 costs ~38 s per
# 10-task step on 2 CPU cores (see benchmarks/PERF.md); `--hparam adapt=all` is the thesis' MAML.
METHODS.register("maml", MethodEntry(
    "maml", "baselines.maml:MAML", datasets=IMAGE_REGRESSION,
    defaults={"distractor": {"adapt": "head", "pixel_labels": True, "pool": 8},
              "shapenet1d": {"adapt": "head"}, "shapenet2d": {"adapt": "head"},
              "pascal1d": {"adapt": "head"}},
    smoke={"inner_steps": 1, "width": 8, "feature_dim": 16, "hidden": 16},
    steps=500))


POSE = ("mcms-occlusion", "mcms-pbr", "mcms-toy")
# On a CPU the three pose methods share 64-wide layers (the thesis' Table 4.7 has 128: --hparam
# hidden=128), so that they differ in the decoder only. Steps: tiny is a quick look (the demo), small
# is what the published chapter-4 records ran (5-8 minutes with two runs sharing 2 cores, the
# best checkpoints at steps 500-1,000 of 1,000: benchmarks/PERF.md, leaderboard/chapter4.md).
_POSE_DEFAULTS = {"hidden": 64}
_POSE_SMOKE = {"hidden": 16, "feature_dim": 8, "width": 4, "point_width": 8, "kp_points": 8}
_POSE_STEPS = {"tiny": 60, "small": 1000}
for _name, _ref, _extra in (("gaml", "baselines.gaml.method:GAML", {}),
                            ("vanilla-ml", "baselines.gaml.method:GAML", {"decoder": "vanilla-ml"}),
                            ("ffb6d-lite", "baselines.gaml.method:FFB6DLite", {})):
    METHODS.register(_name, MethodEntry(
        _name, _ref, datasets=POSE, defaults=dict.fromkeys(POSE, {**_POSE_DEFAULTS, **_extra}),
        smoke=_POSE_SMOKE, steps=20_000, preset_steps=_POSE_STEPS, default_datasets=POSE[:1]))


def methods_for(dataset: str) -> list[str]:
    """The methods registered for ``dataset``, by name or by its task kind."""
    kind = DATASETS.get(dataset).kind
    return [m for m in METHODS.names()
            if dataset in METHODS.get(m).datasets or kind in METHODS.get(m).kinds]


def pinned_fingerprints() -> dict[tuple[str, str], str]:
    """(dataset, preset) -> the pinned fingerprint, for every registered dataset."""
    return {(name, preset): fp for name in DATASETS.names()
            for preset, fp in DATASETS.get(name).fingerprints.items()}
