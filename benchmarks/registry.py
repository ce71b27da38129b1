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
    preset_config: dict[str, dict[str, Any]] = field(default_factory=dict)  # preset -> more such fields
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
    # hyperparameter -> the values `mvbench list` shows as the method's variants (the slot inits)
    variants: dict[str, tuple[str, ...]] = field(default_factory=dict)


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
_MCMS_TINY = {"occlusion": "1c89d52c03c6d5b5553c0bed3e4202db0c1f1b35444c83294fad629cfc8180b8",
              "pbr": "94db6381b40790e2064a45f6ba74b44f149b99d6bd13f9184fa637d6bf42217a",
              "toy": "7d75db9dfd76df555baa53c80582bae870e7db3f2243f8fa1e42dd27aae8c262"}
# MCMS 3.1.0 small, as `mvgen make mcms --occlusion 0.2 --preset small` (and --variant pbr) make it
# on a fresh clone (generators/portable.py keeps the bytes the same across CPUs).
_MCMS_SMALL = {"occlusion": {"small": "dc239efe36b0a49f0bad475e9183a9812dc88c83258b8d43305cb77573f82703"},
               "pbr": {"small": "94daa4fb95b5d98e972158bbbe371adab4f645fb32b698f8b58468bad43191d7"},
               # `mvgen make mcms --variant toy --preset small --workers 1`: 5,460 images in 664 s
               "toy": {"small": "43f5c0515c13206e27b77e43e1ee76ba5a2a7852f6a7ad557d48faf611bbc564"}}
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
# hidden=128), so that they differ in the decoder only. Steps: tiny is a quick look (the demo); small
# is what the chapter-4 records ran (19-28 minutes of training in bfloat16 with two runs sharing 2
# cores, about 1.5x that in fp32; GAML's validation still rising at step 8,000: benchmarks/PERF.md,
# leaderboard/chapter4.md). The earlier 1,000 steps left every method at its floor.
_POSE_DEFAULTS = {"hidden": 64}
_POSE_SMOKE = {"hidden": 16, "feature_dim": 8, "width": 4, "point_width": 8, "kp_points": 8}
_POSE_STEPS = {"tiny": 60, "small": 8000}
for _name, _ref, _extra in (("gaml", "baselines.gaml.method:GAML", {}),
                            ("vanilla-ml", "baselines.gaml.method:GAML", {"decoder": "vanilla-ml"}),
                            ("ffb6d-lite", "baselines.gaml.method:FFB6DLite", {})):
    METHODS.register(_name, MethodEntry(
        _name, _ref, datasets=POSE, defaults=dict.fromkeys(POSE, {**_POSE_DEFAULTS, **_extra}),
        smoke=_POSE_SMOKE, steps=20_000, preset_steps=_POSE_STEPS, default_datasets=POSE[:1]))


# The grasping benchmarks (chapter 7, benchmarks/grasp): a task is one object, a sample one grasp
# trial; a training batch has 0-15 context grasps (the thesis' range) and 15 targets of 10 objects;
# the headline is the error rate at 10 context grasps, the record holds it against K = 0 ... 20 and
# the closed-loop accuracies. The homogeneous twins (uniform density and friction, same objects and
# splits) train `dexnet-homogeneous`, the thesis' pretrained DexNet: `mvbench run --method
# dexnet-homogeneous --dataset letters-homogeneous --eval-dataset letters` tests it on the
# heterogeneous objects.
GRASP_METRICS = ("grasp_error_rate", "grasp_accuracy", "grasp_accuracy_accumulated")
# Bottles can be rebuilt in pybullet (generators.physics.engines): their closed loop also runs there,
# the model trained on mujoco's trials (cross-simulator transfer, the thesis' sim-to-real analogue)
_GRASP_CROSS = {"letters": {}, "bottles": {"cross_engine": "pybullet"}}
_GRASP_TINY = {"letters": "2aa5b6e49fcd9beb3b1842f1a6161ac2263f8ba159aa3457b7900374aade3741",
               "bottles": "d0596b2132d7fa88a20c99aa5a8ce15fa80e2728b449a67922e83b46b6abe804",
               "letters-homogeneous": "5b72fce6086f0a1f19c88ac054ea1c0ea541c074a503e37f874aed6dbcad380b",
               "bottles-homogeneous": "7340ce407279961b007acf205fc6e2d7e94657aed9bcdd9e70a9712e4fe6e060"}
# small, made here (2-core EPYC, shared, 2 workers): letters 76 s (6,300 trials), bottles 21 s (1,920);
# the homogeneous twins 403 s and 85 s at load 6-12
_GRASP_SMALL = {"letters": "64523d2e4f82422f0a84c691f99eab1ab56c8673d1a60316c7962db0f967df83",
                "bottles": "57b31299917a7b13ad25abdc6725d9b22649a602fd456fabec8caa061a11837c",
                "letters-homogeneous": "98f663d68846214d0ee855131aa940b14b5cd032860d13b2c359b2b0e4b7a22b",
                "bottles-homogeneous": "854a0b8cb11c0eb84dba011cc727701790049e5dec6067b30842c858e53fea50"}
for _recipe in ("letters", "bottles"):
    for _name, _config in ((_recipe, {}), (f"{_recipe}-homogeneous", {"homogeneous": True})):
        DATASETS.register(_name, BenchmarkDataset(
            _name, _recipe, inputs=("depth",), label="success", label_kind="binary",
            metrics=GRASP_METRICS + (("grasp_accuracy_cross", "grasp_accuracy_cross_accumulated")
                                     if _GRASP_CROSS[_recipe] else ()),
            headline="grasp_error_rate", config=_config, kind="grasp", context_range=(0, 15), eval_context=10,
            targets=15, tasks_per_batch=10, options=_GRASP_CROSS[_recipe],
            fingerprints={"tiny": _GRASP_TINY[_name], "small": _GRASP_SMALL[_name]}))
GRASP = ("letters", "bottles")
_GRASP_SMOKE = {"width": 4, "hidden": 16}
_GRASP_STEPS = {"tiny": 20}
for _name, _ref, _datasets, _smoke in (
        ("dexnet", "baselines.grasp.dexnet:DexNet", GRASP, _GRASP_SMOKE),
        ("dexnet-homogeneous", "baselines.grasp.dexnet:DexNet",
         ("letters-homogeneous", "bottles-homogeneous"), _GRASP_SMOKE),
        ("igml", "baselines.grasp.igml:IGML", GRASP, _GRASP_SMOKE),
        ("condex", "baselines.grasp.condex:ConDex", GRASP, {**_GRASP_SMOKE, "dim": 16})):
    # IGML's second-order step costs about 3x ConDex's (benchmarks/PERF.md, "Grasping methods")
    METHODS.register(_name, MethodEntry(
        _name, _ref, datasets=_datasets, smoke=_smoke, steps=2000,
        preset_steps={**_GRASP_STEPS, "small": 1000} if _name == "igml" else _GRASP_STEPS))
METHODS.register("random", MethodEntry("random", "baselines.grasp.random_grasp:RandomGrasp", datasets=GRASP,
                                       steps=1))


# The object-discovery benchmarks (chapter 6, benchmarks/discovery): unsupervised training on the
# train images, scored against the label maps. K slots: 5 on dsprites (at most 4 sprites, as the
# thesis' Multi-dSprites) and chairs (4 chairs), 7 on clevr6; clevr10 (3-10 objects, K = 11) is a test
# set only, for models trained on clevr6 (`--eval-dataset clevr10`). clevr and chairs are stored at
# 128 px and fed at 64 on a CPU (input_size).
DISCOVERY_METRICS = ("fg_ari", "ari", "psnr", "ssim", "slots")
_DISCOVERY = {  # name -> (recipe, config, options)
    "dsprites": ("dsprites", {"max_sprites": 4}, {"slots": 5}),
    "clevr6": ("clevr", {"max_objects": 6}, {"slots": 7, "input_size": 64}),
    "chairs": ("chairs", {}, {"slots": 5, "input_size": 64}),
    "clevr10": ("clevr", {"max_objects": 10, "train_images": 0, "val_images": 0},
                {"slots": 11, "input_size": 64, "test_only": True}),
}
_DISCOVERY_TINY = {"dsprites": "b774d451665eb0fd5de3b3913d8bfb2503d02b5b42d818587833fad963c90009",
                   "clevr6": "154ea893e1976f49142219fc3c407fe2bf5353eee69fd8701d918399583abd83",
                   "chairs": "ee6c0d7d3514e5e0c72a7aa2f6f63d1d48bff9a7856ed0da1f4771bbc1cd77ab",
                   "clevr10": "95172d229d75ff473703b36c7f9b573f170386e10dc6bd3a8251d20164b23565"}
# small, made here (2-core EPYC, shared): dsprites 9 s, clevr6 41 s, clevr10 32 s, chairs 102 s
_DISCOVERY_SMALL = {"dsprites": "28983fed56d7b996a5f147ce503e959611f2a32a093f86519c1ecb167ff76437",
                    "clevr6": "ec5f38fe64d540d83588460faafd6399c0bd7c42719e37679d378cb267ec34c8",
                    "chairs": "f333ec6459e8048a43c2b8963ef7b6d866a80860d5ac39f43cc3ef698cc7f95b",
                    "clevr10": "a14fa06db75fa0f8a7d361a2ac2395cb9b87aedb0ad7abed4ec6a3f41c7ac611"}
for _name, (_recipe, _config, _options) in _DISCOVERY.items():
    DATASETS.register(_name, BenchmarkDataset(
        _name, _recipe, inputs=("image",), label="num_objects", label_kind="vector",
        metrics=DISCOVERY_METRICS, headline="fg_ari", tiebreak="psnr", config=_config, kind="discovery",
        options=_options, task_key=("scene",),
        fingerprints={"tiny": _DISCOVERY_TINY[_name], "small": _DISCOVERY_SMALL[_name]}))
DISCOVERY = ("dsprites", "clevr6", "chairs")  # the training sets
_SLOT_SMOKE = {"width": 4, "hidden": 8, "dim": 8, "seeds": 4, "iterations": 2}
for _name, _ref, _inits in (("slot-attention", "baselines.slots.slot_attention:SlotAttention",
                             ("random", "kmeans", "kmeans-direct", "kmeans-shared", "pw", "meanshift",
                              "meanshift-direct")),
                            ("iodine", "baselines.slots.iodine:Iodine",
                             ("random", "kmeans", "kmeans-shared", "pw", "meanshift"))):
    METHODS.register(_name, MethodEntry(
        _name, _ref, datasets=(), kinds=("discovery",), default_datasets=DISCOVERY,
        smoke={**_SLOT_SMOKE, **({"latent": 4} if _name == "iodine" else {})}, steps=2000,
        # small: about 20 minutes a run on the shared 2-core EPYC (benchmarks/PERF.md, "Object discovery")
        preset_steps={"tiny": 20, "small": 250 if _name == "iodine" else 800}, variants={"init": _inits}))


# The few-shot pose benchmarks (chapter 5, benchmarks/fewshot) on the MCMS data the pose sets use (the
# same recipe configs, so the same folders and pinned fingerprints): pbr for LineMOD (clutter),
# occlusion for LineMOD-Occlusion and HomebrewedDB, toy for FewSOL (8 references, 1 query per object).
# A test object's references are its images in scenes other than its queries' (as the queried object
# or one of the other four). MCMS small gives an object 12 images, 40-60 with the scenes it is one of
# the other four in, so at small the pbr and occlusion sets give each test object 80 (20 scenes; Gen6D's
# 64 FPS references), with one test_ic object per training category: a dataset of their own.
FEWSHOT_METRICS = ("add_or_add_s_acc_0.1", "add_acc_0.1", "add_s_acc_0.1", "add_or_add_s_acc_0.3",
                   "add_acc_0.3", "add_s_acc_0.3", "add", "add_s", "add_or_add_s", "ari", "latency_s",
                   "latency_segmentation_s", "latency_adaptation_s", "latency_registration_s",
                   "latency_refinement_s")
_FEWSHOT_SMALL = {"small": {"test_images_per_object": 80, "test_objects": 1}}
# mcms-<variant>-small-test80, made here with `mvgen make mcms ... --preset small --test-images-per-object
# 80 --test-objects 1 --workers 1` (benchmarks/PERF.md, "Few-shot pose on the test80 sets"), and the
# fewest references its test objects have (tests/benchmarks/fewshot checks the tiny ones)
_FEWSHOT_PINS = {"pbr": ({"small": "2897731be073bbeaa0201000a0a13157e9a02780393c2e3a906cf9cb61a6161c"},
                         {"small": 207}),
                 "occlusion": ({"small": "ba07c0c4fda271baecb093713f200e7bf31018b9ebe54f1efd211260eaa63079"},
                               {"small": 252})}
for _variant, _config, _options, _sizes in (
        ("pbr", {"variant": "pbr"}, {}, _FEWSHOT_SMALL),
        ("occlusion", {"occlusion": 0.2}, {}, _FEWSHOT_SMALL),
        ("toy", {"variant": "toy"}, {"max_queries": 1, "default_references": 8}, {})):
    _pins, _fewest = _FEWSHOT_PINS.get(_variant, ({}, {}))
    DATASETS.register(f"fewshot-{_variant}", BenchmarkDataset(
        f"fewshot-{_variant}", "mcms", inputs=("image", "depth"), label="R", label_kind="vector",
        metrics=FEWSHOT_METRICS, headline="add_or_add_s_acc_0.1", tiebreak="add_or_add_s", config=_config,
        preset_config=_sizes, kind="fewshot-pose",
        options={**_options, "max_references": {"tiny": 2, **_fewest}},
        fingerprints={"tiny": _MCMS_TINY[_variant], **(_pins if _sizes else _MCMS_SMALL.get(_variant, {}))}))
FEWSHOT = ("fewshot-pbr", "fewshot-occlusion", "fewshot-toy")
# steps: the base segmentor's training (cached by its fingerprint: every SA6D run and ablation reuses it);
# small: 6,000 (about 30 minutes on one core of the 2-core EPYC, inside the 45; at 2,000 the
# segmentor was the bottleneck, benchmarks/PERF.md "Few-shot pose")
_SA6D_SMOKE = {"width": 4, "dim": 4, "max_iterations": 2}
METHODS.register("sa6d", MethodEntry(
    "sa6d", "baselines.sa6d.method:SA6D", datasets=(), kinds=("fewshot-pose",), smoke=_SA6D_SMOKE,
    steps=2000, preset_steps={"tiny": 2, "small": 6000}, default_datasets=FEWSHOT[:1],
    variants={"ablation": ("none", "no-rpm", "no-rfm", "icp-only")}))
METHODS.register("gen6d-like", MethodEntry(
    "gen6d-like", "baselines.sa6d.method:Gen6DLike", datasets=(), kinds=("fewshot-pose",), steps=1,
    default_datasets=FEWSHOT[:1]))

def methods_for(dataset: str) -> list[str]:
    """The methods registered for ``dataset``, by name or by its task kind."""
    kind = DATASETS.get(dataset).kind
    return [m for m in METHODS.names()
            if dataset in METHODS.get(m).datasets or kind in METHODS.get(m).kinds]


def pinned_fingerprints() -> dict[tuple[str, str], str]:
    """(dataset, preset) -> the pinned fingerprint, for every registered dataset."""
    return {(name, preset): fp for name in DATASETS.names()
            for preset, fp in DATASETS.get(name).fingerprints.items()}
