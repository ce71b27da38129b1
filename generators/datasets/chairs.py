"""Chairs (thesis, chapter 6; uORF's Room-Chair, Yu et al., 2022): 4 chairs on a textured floor, 4 views.

Each scene holds 4 different chairs drawn from a pool of the library's chair category (1,200
distinct shapes in the paper, as ShapeNet's in uORF) at random positions and rotations on one of
50 floor textures, and is photographed from 4 camera viewpoints around it; the camera poses are
stored for novel-view synthesis. Every chair shows at least ``--min-visible-pixels`` pixels in
every view, else it is re-placed. RGB 128x128. The paper preset is the novel-view-synthesis set:
5,000 training and 500 test scenes of 4 views (20,000 and 2,000 images), and 125 val_ic scenes
(500 images, for model selection). Object discovery in the thesis uses 10,000 training and 500
evaluation images: the first 2,500 scenes of ``train`` and the first 125 of ``test_ic`` (rows are
ordered by scene, then view). Cycles for ``paper``, raster for ``small`` and ``tiny``.

Columns (see `generators.datasets.masks`): image, mask, num_objects (always 4), scene, view,
azimuth and elevation of the camera (radians), floor (the texture's index), camera K and pose
(world to camera, OpenCV), and per chair: object (its instance in the library's chair
category), position (world x, y, z of its bounding-box centre, metres) and rotation (about the
world z axis, radians). Mask label k is the same chair in every view of a scene. World z is up;
chairs rest on z = 0 (the floor's top is 1 mm below, so that no chair's feet tie with it in the
depth buffer) and the scene is centred on the origin.

Choices the thesis and uORF leave open, or that differ from uORF:

- Chairs at their real sizes (library metres), resting on the floor, centres uniform in
  [-1.1, 1.1]^2 with their bounding circles (of the bounding box's horizontal diagonal) apart.
- All splits draw chairs from the same pool (object discovery has no categories; the test
  scenes are new arrangements). The 50 floors are procedural textures (checker, stripes and
  noise in random colours and scales), a pure function of ``--asset-seed``.
- The camera is 4.5 m from a point 0.35 m above the origin with a 45-degree field of view; the
  4 views are evenly spaced in azimuth from a random start, each at an elevation uniform in
  [30, 50] degrees. Two directional lights fixed in the world and some ambient light, the same in
  every scene, so that the views of a scene agree.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Literal

import numpy as np

from generators.datasets import masks
from generators.errors import UsageError
from generators.features import Array, Value
from generators.recipe import Sample
from generators.render import CYCLES_MAX_SAMPLES, render
from generators.rotations import rot_z
from generators.scene import Camera, Light, Scene, SceneObject, intrinsics, look_at, rigid

CHAIRS = 4  # per scene
SIZE = 128
FOV_DEG = 45.0
DISTANCE = 4.0
TARGET = np.array([0.0, 0.0, 0.35])
ELEVATION_DEG = (30.0, 50.0)
SPREAD = 1.1  # chair centres in [-SPREAD, SPREAD]^2
GAP = 0.05  # between bounding circles, metres
LIGHTS = (Light("directional", np.array([2.0, -1.5, 4.0]), intensity=3.0),
          Light("directional", np.array([-2.5, 2.0, 2.0]), intensity=1.0))
AMBIENT = 0.4
_FLOOR_STREAM = 0x7F100  # spawn key of the floor textures' stream, apart from the assets' own
_PLACE_TRIES, _ROUNDS, _SCENE_TRIES = 200, 20, 50


@dataclass(frozen=True)
class ChairsConfig(masks.DiscoveryConfig):
    train_scenes: int = field(default=100, metadata={"help": "training scenes (paper: 5,000)"})
    val_scenes: int = field(default=10, metadata={"help": "val_ic scenes, for model selection (paper: 125)"})
    eval_scenes: int = field(default=10, metadata={"help": "test_ic scenes (paper: 500)"})
    views: int = field(default=4, metadata={"help": "camera viewpoints per scene", "min": 1})
    chair_shapes: int = field(default=200, metadata={
        "help": "distinct chairs to draw from (paper: 1,200; the chairs of a scene differ)",
        "min": CHAIRS})
    floor_textures: int = field(default=50, metadata={"help": "distinct floor textures", "min": 1})
    min_visible_pixels: int = field(default=50, metadata={
        "help": "visible pixels each chair keeps in every view, else it is re-placed", "min": 1, "max": 500})
    renderer: Literal["raster", "cycles"] = field(default="raster", metadata={"help": "render backend"})
    samples: int = field(default=128, metadata={"help": "Cycles samples per pixel (denoised)", "min": 1,
                                                "max": CYCLES_MAX_SAMPLES})
    asset_seed: int = field(default=0, metadata={"help": "seed of the procedural chairs and floors"})
    scenes_per_shard: int = field(default=25, metadata={"help": "scenes per shard", "min": 1})

    SIZES = ("train_scenes", "val_scenes", "eval_scenes")
    PER_SHARD = "scenes_per_shard"
    PRESETS = {
        "tiny": {"train_scenes": 2, "val_scenes": 1, "eval_scenes": 1, "chair_shapes": 8, "floor_textures": 4,
                 "scenes_per_shard": 1},
        "small": {},
        "paper": {"train_scenes": 5_000, "val_scenes": 125, "eval_scenes": 500, "chair_shapes": 1_200,
                  "renderer": "cycles"},
    }

    def __post_init__(self) -> None:
        self.check_sizes()


@lru_cache(maxsize=64)
def chair(instance: int, seed: int):
    """A library chair at its real size (the same Python object while cached)."""
    from assets.procedural import make_object

    return make_object("chair", instance, seed)


@lru_cache(maxsize=64)
def floor(index: int, seed: int):
    """Floor texture ``index``: a 40 m square slab whose top is 1 mm below z = 0."""
    from assets.procedural import primitives
    from assets.procedural.asset import Asset, Part, Symmetry
    from assets.procedural.materials import Material

    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_FLOOR_STREAM, index)))
    texture = ("checker", "stripes", "noise")[rng.integers(3)]
    colours = rng.uniform(0.02, 0.5, (2, 3))
    material = Material(tuple(colours[0]), tuple(colours[1]), texture, float(rng.uniform(0.4, 1.2)),
                        roughness=float(rng.uniform(0.5, 0.9)))
    slab = primitives.translate(primitives.box((40.0, 40.0, 0.1)), (0.0, 0.0, -0.051))
    return Asset("floor", index, seed, (Part("floor", slab, material),), Symmetry.none())


def camera(azimuth: float, elevation: float) -> Camera:
    eye = TARGET + DISTANCE * np.array([np.cos(elevation) * np.cos(azimuth),
                                        np.cos(elevation) * np.sin(azimuth), np.sin(elevation)])
    K = intrinsics(SIZE, SIZE, np.radians(FOV_DEG))
    return Camera(K, SIZE, SIZE, look_at(eye, TARGET), znear=0.1, zfar=60.0)


@dataclass
class Placed:
    instance: int
    rotation: float
    xy: np.ndarray
    asset: object

    @property
    def radius(self) -> float:
        return float(np.hypot(*self.asset.extents[:2])) / 2

    @property
    def position(self) -> np.ndarray:
        return np.array([*self.xy, self.asset.extents[2] / 2])

    def pose(self) -> np.ndarray:
        return rigid(rot_z(self.rotation), self.position)


def _place(chair_: Placed, others: list[Placed], rng: np.random.Generator) -> bool:
    """A new rotation and a position apart from ``others`` (False, unchanged, if none found)."""
    for _ in range(_PLACE_TRIES):
        xy = rng.uniform(-SPREAD, SPREAD, 2)
        if all(np.linalg.norm(xy - o.xy) >= chair_.radius + o.radius + GAP for o in others):
            chair_.xy, chair_.rotation = xy, float(rng.uniform(0.0, 2.0 * np.pi))
            return True
    return False


@dataclass
class Layout:
    scene: Scene
    chairs: list[Placed]
    floor: int
    cameras: list[Camera]
    angles: list[tuple[float, float]]  # (azimuth, elevation) per view
    frames: list  # raster frames, with instance maps, one per view


def scene_of(chairs: list[Placed], floor_asset, cam: Camera) -> Scene:
    """The chairs (instance ids 1, 2, ... in order) on the floor (id 0, background)."""
    objects = [SceneObject(floor_asset, rigid(), 0)]
    objects += [SceneObject(c.asset, c.pose(), i) for i, c in enumerate(chairs, start=1)]
    return Scene(cam, objects, list(LIGHTS), background=(0.5, 0.5, 0.5), ambient=AMBIENT)


def _mover(scene: Scene, chairs: list[Placed], rng: np.random.Generator) -> Callable[[list[int]], None]:
    """Re-place chairs ``under`` (indices), in ``chairs`` and in ``scene``."""
    def move(under: list[int]) -> None:
        for i in under:
            if _place(chairs[i], chairs[:i] + chairs[i + 1:], rng):
                scene.objects[i + 1].pose = chairs[i].pose()

    return move


def draw_layout(config: ChairsConfig, rng: np.random.Generator) -> Layout:
    """Chairs, floor and cameras of one scene, every chair with enough pixels in every view."""
    floor_index = int(rng.integers(config.floor_textures))
    start = rng.uniform(0.0, 2.0 * np.pi)
    angles = [(float((start + 2.0 * np.pi * v / config.views) % (2.0 * np.pi)),
               float(np.radians(rng.uniform(*ELEVATION_DEG)))) for v in range(config.views)]
    cameras = [camera(a, e) for a, e in angles]
    assets = [(int(i), chair(int(i), config.asset_seed))
              for i in rng.choice(config.chair_shapes, CHAIRS, replace=False)]
    for _ in range(_SCENE_TRIES):
        chairs = [Placed(i, 0.0, np.full(2, np.inf), a) for i, a in assets]
        if not all(_place(c, chairs[:k], rng) for k, c in enumerate(chairs)):
            continue
        scene = scene_of(chairs, floor(floor_index, config.asset_seed), cameras[0])
        frames = masks.until_visible(scene, cameras, CHAIRS, config.min_visible_pixels,
                                     _mover(scene, chairs, rng), _ROUNDS)
        if frames is not None:
            return Layout(scene, chairs, floor_index, cameras, angles, frames)
    raise UsageError(f"cannot place {CHAIRS} chairs with {config.min_visible_pixels} visible pixels in "
                     "every view; lower --min-visible-pixels")


class Chairs(masks.DiscoveryRecipe):
    name = "chairs"
    version = "2.0.0"
    description = "uORF-style scenes of 4 chairs on textured floors, 4 posed views each (RGB 128x128)"
    Config = ChairsConfig
    image_side = SIZE

    def scene_columns(self, config: ChairsConfig):
        return {
            "view": Value("int64"), "azimuth": Value("float64"),
            "elevation": Value("float64"), "floor": Value("int64"), **masks.camera_columns(),
            "object": Array("int32", (CHAIRS,)), "position": Array("float64", (CHAIRS, 3)),
            "rotation": Array("float64", (CHAIRS,)),
        }

    def rows_per_scene(self, config: ChairsConfig) -> int:
        return config.views

    def scene_rows(self, config: ChairsConfig, rng: np.random.Generator) -> Iterator[Sample]:
        layout = draw_layout(config, rng)
        chairs = layout.chairs
        per_chair = {"object": np.array([c.instance for c in chairs], np.int32),
                     "position": np.array([c.position for c in chairs]),
                     "rotation": np.array([c.rotation for c in chairs])}
        for view, (cam, (azimuth, elevation), frame) in enumerate(
                zip(layout.cameras, layout.angles, layout.frames, strict=True)):
            if config.renderer != "raster":
                layout.scene.camera = cam
                frame = render(layout.scene, config.renderer, samples=config.samples, denoise=True)
            yield {
                "image": frame.rgb, "mask": masks.label_map(frame.instance, CHAIRS),
                "num_objects": CHAIRS, "view": view, "azimuth": azimuth, "elevation": elevation,
                "floor": layout.floor, **masks.camera_values(cam), **per_chair,
            }

    def caption(self, row: Sample) -> str:
        return f"#{row['scene']} view {row['view']}" if "view" in row else masks.caption(row)
