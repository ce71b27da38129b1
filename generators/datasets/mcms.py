"""MCMS (thesis, chapter 4): multi-category, multi-scene RGB-D images for cross-category 6D pose.

Three variants (``--variant``):

- ``toy``: one object per image, in a random orientation, on a random real photograph
  (the library's or ``--backgrounds DIR``, e.g. SUN2012). 20 training categories, 5 unseen.
- ``pbr``: five objects dropped onto a textured floor and settled, in a room with textured walls
  and 1-4 random lights, photographed by a camera that circles the queried object at a range of
  distances and elevations (`generators.scenes.tabletop`); the queried object is not occluded
  (occlusion exactly 0) and, by default, not truncated. 19 training categories, 5 unseen.
- ``occlusion``: as ``pbr`` with ``--min-occlusion`` to ``--occlusion`` (default 5-20%, the
  thesis') of the queried object hidden by the others. ``--occlusion X`` alone implies it.

Splits (`MCMSConfig.PRESETS`): paper: 30 training, 5 validation (val_ic) and 30 held-out (test_ic)
objects per training category, 30 per unseen category (test_cc), 50 images each, 640x480,
Cycles; small: 18, 1, 3 and 3 objects, 12 images, 256x192, raster (3.1.0; 3.0.0's 6 training objects
per category let the chapter-4 methods overfit, see benchmarks/PERF.md).

Each image has one queried object (index 0 of every per-object array, instance id 1 in the
masks); the other four come from other categories of the same split (from the training split when
the split has too few categories, so that no held-out object appears in a training image). A
scene gives ``--views-per-scene`` images; an object's ``--images-per-object`` images come from
as many scenes as needed, each with its own drop, room and lights. A camera that misses the
bounds is redrawn (``--camera-retries``; counted in the ``camera_retries`` column and the card's
totals), and a scene that fails that many times is rebuilt (``scene_retries``), so no physically
based render is ever thrown away. The stored masks are the raster ones, so the stored fractions
satisfy the bounds exactly.

Columns (N = 5 objects; entries past ``num_objects`` padded with -1 / NaN / ""):

- ``image`` RGB PNG; ``depth`` EXR, metres along the optical axis (0: nothing hit);
- ``mask``: uint8 label map of the modal (visible) masks, 0 background (floor, walls, photo),
  k = object k; ``amodal``: uint8 bit field, bit k - 1 set where object k would be seen alone;
- ``K`` (3, 3) and the world-to-camera ``camera_R`` / ``camera_t``;
- per object: ``categories``, ``objects`` (instance), ``meshes`` (the path of its mesh file in
  the dataset, see below), ``scales`` (factor applied to the source's mesh), ``diameters``
  (metres), ``extents`` (bounding box, metres), ``symmetries``, ``R`` (N, 3, 3) and ``t`` (N, 3)
  object to camera, ``bbox_visib`` and ``bbox_obj`` (x, y, w, h of the modal mask and of the
  amodal mask on the large canvas, pixels; bop_toolkit's conventions: w = x_max - x_min over pixel
  indices, and -1s for both boxes of an object with no visible pixel), ``px_count_visib`` /
  ``px_count_amodal`` / ``px_count_all`` (modal, amodal inside the image, amodal on the canvas),
  ``occlusion``, ``truncation``, ``visib_fract`` (BOP's: modal / canvas), ``keypoints_3d`` (N, 9, 3, object
  frame) and ``keypoints_2d`` (N, 9, 2, pixels);
- ``category`` and ``object`` of the queried object, ``scene`` (the physical scene: unique over
  the dataset, shard i's from i * 1,000,000), ``view``, ``num_objects``,
  ``camera_retries`` and ``scene_retries`` (spent on this image).

Meshes: the dataset holds the mesh of every object of every split, beside the shards, as
``assets/meshes/<category>-<instance>.ply`` (the ``meshes`` entry; the card lists each file with
its sha256, and the fingerprint covers them): a binary little-endian PLY (`generators.ply`) of
the object as it is in the images, in its frame (the stored poses map it into the camera), in
metres at the stored scale: double x, y, z, the sRGB colour of its part per vertex, triangles.
``Dataset.mesh(row["meshes"][k])`` reads one as a trimesh; ``mvgen export bop`` and the
benchmark's ADD model points read them so.

Choices of ours where the thesis is silent:

- Object size: the library's instances span 8 cm (a mug) to 70 m (an airplane), and five of them
  at their own real size cannot share one framed tabletop scene; ``--object-scale tabletop``
  (default) rescales each object uniformly to a diameter drawn per object from
  ``--object-diameter`` (0.10-0.40 m, LineMOD-like), as the thesis' ShapeNet models are
  size-normalised; ``--object-scale real`` keeps the library's sizes (then the camera distance,
  in diameters of the queried object, still frames it, but a large neighbour can hide it).
- Camera distance in multiples of the queried object's diameter (1.5-3.0), elevation 15-60
  degrees above the floor, vertical field of view 45 degrees, looking at the object's centre with
  a jitter of 10% of its diameter; the azimuth advances by 360 / views between the scene's images.
  The queried object shows at least 64 pixels.
- Camera clearance: every vertex of every object of an image is at least 5 cm in front of the
  camera (`CAMERA_CLEARANCE`), so no object crosses the camera plane or lies behind it.
- Pixel coordinates (``K``, ``keypoints_2d``, the boxes): pixel (i, j)'s centre is at (i, j), as in
  OpenCV; the card's ``labels`` say so, and ``mvgen export bop`` moves the principal point by +0.5
  for bop_toolkit's renderers, which sample pixel i at i + 0.5.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np

from generators import asset_source
from generators.errors import UsageError
from generators.features import Array, FloatMap, Image, Value
from generators.recipe import FileSpec, Recipe, RecipeConfig, Sample, ShardSpec, SizeEstimate
from generators.render import CYCLES_MAX_SAMPLES, render
from generators.splits import chunks, object_splits

if TYPE_CHECKING:
    from assets.procedural.asset import Asset
    from generators.scenes.tabletop import Framing, Shot

MAX_OBJECTS = 5
SCENES_PER_SHARD = 1_000_000  # scene ids of shard i start at i * SCENES_PER_SHARD
TOY_TRAIN = (
    "airplane",
    "bag",
    "basket",
    "bathtub",
    "bed",
    "bench",
    "birdhouse",
    "bookshelf",
    "cabinet",
    "car",
    "camera",
    "chair",
    "helmet",
    "motorcycle",
    "mug",
    "pillow",
    "table",
    "train",
    "vessel",
    "washer",
)
TOY_TEST = ("bus", "cap", "laptop", "piano", "remote")
PBR_TRAIN = (
    "airplane",
    "bag",
    "bathtub",
    "bed",
    "bench",
    "bookshelf",
    "bus",
    "cabinet",
    "camera",
    "cap",
    "chair",
    "earphone",
    "motorcycle",
    "mug",
    "table",
    "train",
    "vessel",
    "washer",
    "printer",
)
PBR_TEST = ("birdhouse", "car", "laptop", "piano", "sofa")
THESIS_OCCLUSION = (0.05, 0.20)
FOV_Y_DEG = 45.0
MIN_VISIBLE_PIXELS = 64  # the queried object must show at least this many pixels
# Every vertex of every object of an image lies at least this far in front of the camera (metres,
# along the optical axis), so no object crosses the camera plane or lies behind it, the camera is
# at least this far outside each one, and no pixel of an object is nearer (bop_toolkit's renderers
# clip at the near plane).
CAMERA_CLEARANCE = 0.05
# bop_toolkit's box conventions (misc.calc_2d_bbox, calc_gt_info.py), as the card states them
BOX_CONVENTION = {"format": "x, y, w, h", "width": "x_max - x_min", "invisible": [-1, -1, -1, -1]}
MESH_BYTES = 64 * 1024  # about the size of an object's PLY (40-75 KB in the tiny and small presets)


@dataclass(frozen=True)
class MCMSConfig(RecipeConfig):
    variant: Literal["toy", "pbr", "occlusion"] | None = field(
        default=None,
        metadata={"help": "toy | pbr | occlusion (default: occlusion if --occlusion > 0, else pbr)"},
    )
    occlusion: float = field(
        default=0.0,
        metadata={
            "help": "largest occluded fraction of the queried object; > 0 implies --variant occlusion "
            "(default there: 0.2)",
            "min": 0.0,
            "below": 1.0,
        },
    )
    min_occlusion: float = field(
        default=0.05,
        metadata={"help": "smallest occluded fraction (occlusion variant)", "min": 0.0, "below": 1.0},
    )
    max_truncation: float = field(
        default=0.0,
        metadata={"help": "largest truncated fraction of the queried object (0: fully inside the image)",
                  "min": 0.0, "below": 1.0},
    )
    train_categories: tuple[str, ...] = field(default=(), metadata={"help": "default: the variant's 20 / 19"})
    test_categories: tuple[str, ...] = field(default=(), metadata={"help": "default: the variant's 5 unseen"})
    train_objects: int = field(
        default=18, metadata={"help": "training objects per training category (paper 30)", "min": 1}
    )
    val_objects: int = field(default=1, metadata={"help": "val_ic objects per training category (paper 5)"})
    test_objects: int = field(
        default=3, metadata={"help": "test_ic objects per training category (paper 30)"}
    )
    test_cc_objects: int = field(default=3, metadata={"help": "objects per unseen category (paper 30)"})
    images_per_object: int = field(default=12, metadata={"help": "images per queried object (paper 50)",
                                                         "min": 1})
    test_images_per_object: int = field(
        default=0,
        metadata={"help": "images per queried test_ic / test_cc object (0: --images-per-object); the "
                          "few-shot benchmarks' 64 references need more", "min": 0},
    )
    views_per_scene: int = field(default=4, metadata={"help": "images per scene (camera azimuths)", "min": 1})
    width: int = field(default=256, metadata={"help": "image width in pixels (paper 640)", "min": 32})
    height: int = field(default=192, metadata={"help": "image height in pixels (paper 480)", "min": 32})
    renderer: Literal["raster", "cycles"] = field(default="raster", metadata={"help": "render backend"})
    samples: int = field(default=16, metadata={"help": "Cycles samples per pixel", "min": 1,
                                               "max": CYCLES_MAX_SAMPLES})
    denoise: bool = field(default=True, metadata={"help": "OpenImageDenoise on Cycles renders"})
    object_scale: Literal["tabletop", "real"] = field(
        default="tabletop",
        metadata={"help": "tabletop: rescale objects to --object-diameter; real: the library's sizes"},
    )
    object_diameter: tuple[float, ...] = field(
        default=(0.10, 0.40),
        metadata={"help": "diameter range (metres) of tabletop objects", "length": 2, "above": 0.0,
                  "max": 100.0},
    )
    camera_distance: tuple[float, ...] = field(
        default=(1.5, 3.0),
        metadata={"help": "camera distance range, in diameters of the queried object", "length": 2,
                  "above": 0.5, "max": 1000.0},
    )
    camera_elevation_deg: tuple[float, ...] = field(
        default=(15.0, 60.0),
        metadata={"help": "camera elevation range above the floor, degrees", "length": 2, "min": 0.0,
                  "below": 90.0},
    )
    camera_retries: int = field(
        default=60, metadata={"help": "camera draws per image before the scene is rebuilt", "min": 1}
    )
    scene_retries: int = field(default=20, metadata={"help": "scene rebuilds per image before giving up",
                                                     "min": 1})
    assets: str | None = field(
        default=None,
        metadata={
            "help": "a folder of meshes (ShapeNetCore v2 or category/*.obj) instead of the procedural library"
        },
    )
    backgrounds: str | None = field(
        default=None,
        metadata={"help": "a folder of background photographs for the toy variant (default: the library's)"},
    )
    asset_seed: int = field(default=0, metadata={"help": "seed of the procedural object library"})
    objects_per_shard: int = field(default=8, metadata={"help": "queried objects per shard", "min": 1})

    PRESETS = {
        "tiny": {
            "train_categories": ("car", "mug", "chair"),
            "test_categories": ("laptop",),
            "train_objects": 2,
            "val_objects": 1,
            "test_objects": 1,
            "test_cc_objects": 2,
            "images_per_object": 4,
            "views_per_scene": 2,
            "width": 128,
            "height": 96,
        },
        "small": {},
        "paper": {
            "train_objects": 30,
            "val_objects": 5,
            "test_objects": 30,
            "test_cc_objects": 30,
            "images_per_object": 50,
            "views_per_scene": 5,
            "width": 640,
            "height": 480,
            "renderer": "cycles",
        },
    }

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # frozen: resolve the implied values once, so the card holds them
        variant = self.variant
        if variant is None:
            variant = "occlusion" if self.occlusion > 0 else "pbr"
        if variant != "occlusion" and self.occlusion > 0:
            raise UsageError(
                f"--occlusion {self.occlusion} contradicts --variant {variant} "
                "(occluded queries are the occlusion variant)"
            )
        set_(self, "variant", variant)
        if variant == "occlusion" and self.occlusion == 0:
            set_(self, "occlusion", THESIS_OCCLUSION[1])
        if variant == "occlusion" and not 0.0 <= self.min_occlusion < self.occlusion:
            raise UsageError(
                f"--min-occlusion must be in [0, --occlusion), got {self.min_occlusion} "
                f"with --occlusion {self.occlusion}"
            )
        train, test = (TOY_TRAIN, TOY_TEST) if variant == "toy" else (PBR_TRAIN, PBR_TEST)
        set_(self, "train_categories", tuple(self.train_categories) or train)
        set_(self, "test_categories", tuple(self.test_categories) or test)
        asset_source.check_categories(self.train_categories, self.test_categories, self.assets)
        for name in ("object_diameter", "camera_distance", "camera_elevation_deg"):
            low, high = getattr(self, name)
            if not low <= high:
                raise UsageError(f"--{name.replace('_', '-')} takes LOW HIGH with LOW <= HIGH, "
                                 f"got {low:g} {high:g}")

    @property
    def multi(self) -> bool:
        return self.variant != "toy"

    @property
    def occlusion_bounds(self) -> tuple[float, float]:
        return (self.min_occlusion, self.occlusion) if self.variant == "occlusion" else (0.0, 0.0)


def mesh_file(category: str, instance: int) -> str:
    """Where the dataset holds the mesh of an object (the ``meshes`` entry)."""
    return f"assets/meshes/{re.sub(r'[^A-Za-z0-9_.-]', '_', category)}-{instance:06d}.ply"


def framing(config: MCMSConfig) -> Framing:
    """The camera shell and visibility bounds of the config's images."""
    from generators.scenes.tabletop import Framing

    return Framing(config.width, config.height, FOV_Y_DEG, tuple(config.camera_distance),
                   tuple(config.camera_elevation_deg), config.occlusion_bounds, config.max_truncation,
                   MIN_VISIBLE_PIXELS, config.camera_retries, config.scene_retries, CAMERA_CLEARANCE)


def scene_asset(config: MCMSConfig, category: str, instance: int) -> Asset:
    """An object as it is in the images (at tabletop size unless ``--object-scale real``)."""
    from generators.scenes.tabletop import tabletop_asset

    diameter = tuple(config.object_diameter) if config.object_scale == "tabletop" else None
    return tabletop_asset(category, instance, config.asset_seed, config.assets, diameter)


def _symmetry(asset: Asset) -> str:
    s = asset.symmetry
    kind = getattr(s, "kind", "none")
    if kind == "none":
        return "none"
    axis = ",".join(f"{v:g}" for v in s.axis)
    return f"{kind}:{axis}" + (f":{s.order}" if kind == "discrete" else "")


class MCMS(Recipe):
    name = "mcms"
    version = "3.1.0"
    description = "Multi-category, multi-scene RGB-D 6D pose (toy | pbr | occlusion), five objects per image"
    Config = MCMSConfig
    totals = ("camera_retries", "scene_retries")

    def features(self, config: MCMSConfig):
        n = MAX_OBJECTS
        return {
            "image": Image(3),
            "depth": FloatMap(),
            "mask": Image(1),
            "amodal": Image(1),
            "category": Value("string"),
            "object": Value("int64"),
            "scene": Value("int64"),
            "view": Value("int64"),
            "num_objects": Value("int64"),
            "K": Array("float64", (3, 3)),
            "camera_R": Array("float64", (3, 3)),
            "camera_t": Array("float64", (3,)),
            "categories": Array("string", (n,)),
            "objects": Array("int64", (n,)),
            "meshes": Array("string", (n,)),
            "scales": Array("float64", (n,)),
            "diameters": Array("float64", (n,)),
            "extents": Array("float64", (n, 3)),
            "symmetries": Array("string", (n,)),
            "R": Array("float64", (n, 3, 3)),
            "t": Array("float64", (n, 3)),
            "bbox_visib": Array("int64", (n, 4)),
            "bbox_obj": Array("int64", (n, 4)),
            "px_count_visib": Array("int64", (n,)),
            "px_count_amodal": Array("int64", (n,)),
            "px_count_all": Array("int64", (n,)),
            "occlusion": Array("float64", (n,)),
            "truncation": Array("float64", (n,)),
            "visib_fract": Array("float64", (n,)),
            "keypoints_3d": Array("float64", (n, 9, 3)),
            "keypoints_2d": Array("float64", (n, 9, 2)),
            "camera_retries": Value("int64"),
            "scene_retries": Value("int64"),
        }

    def splits(self, config: MCMSConfig) -> dict[str, list[tuple[str, int]]]:
        """Objects 0 .. train-1 of each training category train, the next val_objects val_ic, the
        next test_objects test_ic; objects 0 .. test_cc-1 of each unseen category test_cc."""
        counts = (config.train_objects, config.val_objects, config.test_objects)
        return object_splits(config.train_categories, config.test_categories, counts, config.test_cc_objects)

    def num_rows(self, config: MCMSConfig) -> int:
        """In closed form, so that an absurd size is refused before any object list is made."""
        return sum(n * images_per_object(config, split) for split, n in _objects_per_split(config).items())

    def dirname(self, config: MCMSConfig, preset: str) -> str:
        """``mcms-<variant>-<preset>``, and ``-test<N>`` with ``--test-images-per-object N``."""
        extra = f"-test{config.test_images_per_object}" if config.test_images_per_object else ""
        return super().dirname(config, preset) + extra

    def estimate(self, config: MCMSConfig) -> SizeEstimate:
        """`Recipe.estimate` plus the meshes (one per object, MESH_BYTES each, about)."""
        shards = super().estimate(config)
        meshes = sum(_objects_per_split(config).values()) * MESH_BYTES
        return dataclasses.replace(shards, bytes=shards.bytes + meshes)

    def plan(self, config: MCMSConfig) -> list[ShardSpec]:
        if config.backgrounds is not None and not Path(config.backgrounds).is_dir():
            raise UsageError(f"--backgrounds {config.backgrounds}: no such folder")
        by_split = self.splits(config)
        last = config.train_objects + config.val_objects + config.test_objects
        asset_source.check_assets(
            config.assets,
            {
                **dict.fromkeys(config.train_categories, last),
                **dict.fromkeys(config.test_categories, config.test_cc_objects),
            },
        )
        objects = [o for split in by_split.values() for o in split]
        if len({mesh_file(*o) for o in objects}) < len(objects):
            raise UsageError("two categories of --assets differ only in characters other than "
                             "letters, digits, '_', '.' and '-'; rename one")
        if config.multi:
            for name in by_split:
                if len({c for c, _ in _distractor_pool(name, by_split)}) < 2:
                    raise UsageError(
                        f"split {name} has no objects of another category for the other "
                        "four objects of a scene; give it more categories"
                    )
        return [
            ShardSpec(split, len(group) * images_per_object(config, split), group)
            for split, objects in by_split.items()
            for group in chunks(objects, config.objects_per_shard)
        ]

    def files(self, config: MCMSConfig) -> list[FileSpec]:
        """The mesh of every object (each appears in images of its own split, at least)."""
        return [FileSpec(mesh_file(c, i), (c, i)) for split in self.splits(config).values() for c, i in split]

    def make_file(self, config: MCMSConfig, spec: FileSpec) -> bytes:
        from assets.procedural.textures import srgb8
        from generators.ply import ply_bytes

        asset = scene_asset(config, *spec.payload)
        colors = np.concatenate([np.tile(srgb8(p.material.color), (len(p.mesh.vertices), 1))
                                 for p in asset.parts])  # `mesh` concatenates the parts' vertices
        return ply_bytes(asset.mesh.vertices, asset.mesh.faces, colors=colors,
                         comment=f"mvsuite mcms {spec.payload[0]} {spec.payload[1]}, metres")

    def make_shard(self, config: MCMSConfig, spec: ShardSpec, rng: np.random.Generator) -> Iterator[Sample]:
        by_split = self.splits(config)
        pool = (_distractor_pool(spec.split, by_split), len(by_split.get(spec.split, [])))
        scene_index = SCENES_PER_SHARD * spec.index  # unique over the dataset, whatever the workers
        per_object = images_per_object(config, spec.split)
        for category, instance in spec.payload:
            made = 0
            while made < per_object:
                want = min(config.views_per_scene, per_object - made)
                build = _pbr_images if config.multi else _toy_images
                for sample in build(config, rng, category, instance, pool, want, made):
                    sample["scene"] = scene_index
                    yield sample
                    made += 1
                scene_index += 1

    def label_conventions(self, config: MCMSConfig) -> dict[str, dict]:
        """How to read ``K``, the boxes and the 2D keypoints: pixel (i, j)'s centre is at u = i,
        v = j (OpenCV's convention); an OpenGL renderer that samples pixel i at i + 0.5, such as
        bop_toolkit's with its projection from ``K``, needs the principal point moved by +0.5,
        which ``mvgen export bop`` does."""
        return {"K": {"pixel_centre": "integer", "opengl_principal_point_offset": 0.5},
                "keypoints_2d": {"pixel_centre": "integer"},
                "bbox_obj": dict(BOX_CONVENTION), "bbox_visib": dict(BOX_CONVENTION),
                "camera_clearance_m": {"value": CAMERA_CLEARANCE}}

    def caption(self, row: Sample) -> str:
        occ = row.get("occlusion")
        occ = f" occ{100 * float(np.asarray(occ)[0]):.0f}%" if occ is not None else ""
        return f"{row.get('category', '')} {row.get('object', '')}{occ}"

    def annotate(self, image: np.ndarray, row: Sample) -> np.ndarray:
        from generators.datasets.mcms_preview import annotate

        return annotate(image, row)

    def info(self, dataset) -> list[str]:
        """The queried object's occlusion and truncation ranges per split (the retries spent are
        the card's totals, which `mvgen info` shows already)."""
        lines = ["", "queried object (per split): occlusion and truncation ranges"]
        for split in dataset.splits:
            table = dataset.read_table(split, ["occlusion", "truncation"])
            occ = np.array([v[0] for v in table.column("occlusion").to_pylist()])
            trunc = np.array([v[0] for v in table.column("truncation").to_pylist()])
            lines.append(
                f"  {split:<8} occlusion {occ.min():.3f}-{occ.max():.3f} (mean {occ.mean():.3f}), "
                f"truncation {trunc.min():.3f}-{trunc.max():.3f}"
            )
        return lines


def images_per_object(config: MCMSConfig, split: str) -> int:
    """The images of each queried object of ``split``: ``--test-images-per-object`` for the test
    splits where it is set, else ``--images-per-object``."""
    if split in ("test_ic", "test_cc") and config.test_images_per_object:
        return config.test_images_per_object
    return config.images_per_object


def _objects_per_split(config: MCMSConfig) -> dict[str, int]:
    """How many objects each split of `MCMS.splits` has, in closed form."""
    trained, unseen = len(config.train_categories), len(config.test_categories)
    return {"train": trained * config.train_objects, "val_ic": trained * config.val_objects,
            "test_ic": trained * config.test_objects, "test_cc": unseen * config.test_cc_objects}


def _distractor_pool(split: str, by_split: dict[str, list[tuple[str, int]]]) -> list[tuple[str, int]]:
    """The objects the other four of a ``split`` scene are drawn from: the split's own, then (for a
    held-out split with too few) the training split's, never held-out objects in training images."""
    objs = by_split.get(split, [])
    if split == "train":
        return objs
    return objs + [o for o in by_split.get("train", []) if o not in objs]


def _pick_others(
    rng: np.random.Generator, pool: list[tuple[str, int]], category: str, count: int, own: int
) -> list[tuple[str, int]]:
    """``count`` objects of other categories: distinct while the pool allows, the split's own
    (the first ``own`` of the pool) first, repeating only when the pool has fewer than ``count``."""
    first = [o for o in pool[:own] if o[0] != category]
    rest = [o for o in pool[own:] if o[0] != category]
    picks = [first[i] for i in rng.permutation(len(first))[:count]]
    picks += [rest[i] for i in rng.permutation(len(rest))[: count - len(picks)]]
    others = first + rest
    while len(picks) < count:
        picks.append(others[int(rng.integers(len(others)))])
    return picks


def _final_render(config: MCMSConfig, scene, frame):
    """The stored image: a Cycles render of the accepted scene, or its raster frame."""
    if config.renderer == "cycles":
        return render(scene, "cycles", samples=config.samples, denoise=config.denoise)
    return frame


def _pbr_images(
    config: MCMSConfig,
    rng: np.random.Generator,
    category: str,
    instance: int,
    pool: tuple[list[tuple[str, int]], int],
    want: int,
    start_view: int,
) -> Iterator[Sample]:
    """Up to ``want`` images of one scene around the queried object (see `tabletop.scene_shots`)."""
    from generators.scenes.tabletop import SceneError, scene_shots

    def draw_objects(r: np.random.Generator) -> list[Asset]:
        keys = [(category, instance), *_pick_others(r, pool[0], category, MAX_OBJECTS - 1, pool[1])]
        return [scene_asset(config, c, i) for c, i in keys]

    try:
        assets, shots, rebuilt = scene_shots(rng, draw_objects, framing(config), want,
                                             config.views_per_scene, config.asset_seed)
    except SceneError as exc:
        raise RuntimeError(f"mcms: {category}/{instance}: {exc}") from exc
    for k, shot in enumerate(shots):
        frame = _final_render(config, shot.scene, shot.frame)
        yield _sample(config, shot, frame, assets, start_view + k, rebuilt if k == 0 else 0)


def _toy_images(
    config: MCMSConfig,
    rng: np.random.Generator,
    category: str,
    instance: int,
    pool: tuple[list[tuple[str, int]], int],
    want: int,
    start_view: int,
) -> Iterator[Sample]:
    """``want`` images of the object alone in a random orientation on a real photograph."""
    from assets.procedural.backgrounds import real_background
    from generators.compositing import composite, coverage
    from generators.scenes.tabletop import SceneError, alone_shots

    asset = scene_asset(config, category, instance)
    shots = alone_shots(rng, asset, framing(config), want)
    for v in range(want):
        try:
            shot = next(shots)
        except SceneError as exc:
            raise RuntimeError(f"mcms: {category}/{instance}: {exc}") from exc
        frame = _final_render(config, shot.scene, shot.frame)
        background = real_background(rng, (config.height, config.width), config.backgrounds)
        frame.rgb, _ = composite(frame.rgb, coverage(frame), background)
        yield _sample(config, shot, frame, [asset], start_view + v, 0)


def _sample(config: MCMSConfig, shot: Shot, frame, assets: list[Asset], view: int, scene_retries: int
            ) -> Sample:
    """The row of an accepted image: ``frame`` is the stored rendering of ``shot.scene``, whose first
    objects are ``assets`` (the queried one first)."""
    from generators.render.visibility import mask_box

    scene, vis = shot.scene, shot.visibility
    n, count = MAX_OBJECTS, len(assets)
    keys = [(a.category, a.instance) for a in assets]
    cam = scene.camera
    mask = np.zeros((cam.height, cam.width), np.uint8)
    amodal = np.zeros((cam.height, cam.width), np.uint8)
    for k in range(count):
        mask[vis.modal[k]] = k + 1
        amodal |= vis.amodal[k].astype(np.uint8) << k
    R = np.full((n, 3, 3), np.nan)
    t = np.full((n, 3), np.nan)
    kp3 = np.full((n, 9, 3), np.nan)
    kp2 = np.full((n, 9, 2), np.nan)
    bbox_visib = np.full((n, 4), -1, np.int64)
    bbox_obj = np.full((n, 4), -1, np.int64)
    for k, asset in enumerate(assets):
        R[k], t[k] = scene.object_to_camera(k)
        kp3[k] = asset.keypoints
        cam_pts = kp3[k] @ R[k].T + t[k]
        uv = cam_pts @ cam.K.T
        kp2[k] = uv[:, :2] / uv[:, 2:3]
        bbox_visib[k] = mask_box(vis.modal[k])
        if vis.modal_pixels[k] > 0:  # bop_toolkit's calc_gt_info: -1s for an object with no visible pixel
            bbox_obj[k] = vis.canvas_boxes[k]

    def pad(values, fill, dtype=None):
        out = np.full(n, fill, dtype=dtype or np.asarray(fill).dtype)
        out[:count] = values
        return out

    occlusion, truncation = vis.occlusion[:count], vis.truncation[:count]
    return {
        "image": frame.rgb,
        "depth": frame.depth.astype(np.float32),
        "mask": mask,
        "amodal": amodal,
        "category": keys[0][0],
        "object": keys[0][1],
        "scene": -1,
        "view": view,
        "num_objects": count,
        "K": cam.K.copy(),
        "camera_R": cam.world_to_camera[:3, :3].copy(),
        "camera_t": cam.world_to_camera[:3, 3].copy(),
        "categories": pad([c for c, _ in keys], "", object),
        "objects": pad([i for _, i in keys], -1, np.int64),
        "meshes": pad([mesh_file(c, i) for c, i in keys], "", object),
        "scales": pad([a.scale for a in assets], np.nan),
        "diameters": pad([a.diameter for a in assets], np.nan),
        "extents": np.vstack([*[a.extents for a in assets], np.full((n - count, 3), np.nan)]),
        "symmetries": pad([_symmetry(a) for a in assets], "", object),
        "R": R,
        "t": t,
        "bbox_visib": bbox_visib,
        "bbox_obj": bbox_obj,
        "px_count_visib": pad(vis.modal_pixels[:count], -1, np.int64),
        "px_count_amodal": pad(vis.amodal_pixels[:count], -1, np.int64),
        "px_count_all": pad(vis.canvas_pixels[:count], -1, np.int64),
        "occlusion": pad(occlusion, np.nan),
        "truncation": pad(truncation, np.nan),
        "visib_fract": pad(vis.modal_pixels[:count] / np.maximum(vis.canvas_pixels[:count], 1), np.nan),
        "keypoints_3d": kp3,
        "keypoints_2d": kp2,
        "camera_retries": shot.camera_retries,
        "scene_retries": scene_retries,
    }


def decode_amodal(bits: np.ndarray, count: int = MAX_OBJECTS) -> np.ndarray:
    """(count, H, W) bool amodal masks from the ``amodal`` bit field."""
    return np.stack([(bits >> k) & 1 for k in range(count)]).astype(bool)
