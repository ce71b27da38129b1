"""CLEVR (thesis, chapter 6): scenes of 3 to 4, 6 or 10 simple objects, for object discovery.

Cubes, spheres and cylinders in two sizes, eight colours and two materials (rubber and metal) on
a grey floor, under CLEVR's key, fill and back lights; camera and lights jitter a little from scene
to scene. ``--max-objects`` 4, 6 or 10 makes CLEVR4, CLEVR6 or CLEVR10: each scene holds 3 to that
many objects (uniform). Objects never overlap and each shows at least ``--min-visible-pixels``
pixels, else it is re-placed. RGB 128x128, the crop and resize of CLEVR that slot models use. The
thesis trains on 5,000 CLEVR4 or 10,000 CLEVR6 images and evaluates on 500 of each, and tests
generalisation on CLEVR10 only (500 images, no training set): the paper preset follows
``--max-objects``, with 500 val_ic images (model selection) beside a training set. Cycles for
``paper``, raster for ``small`` and ``tiny``.

Columns (see `generators.datasets.masks`): image, mask, num_objects, scene, camera K and pose, and
per object (padded to ``max_objects``): shape (code into `SHAPES`), colour (`COLOURS`), size
(`SIZES`), material (`MATERIALS`), position (world x, y, z of its centre, metres) and rotation
(about the world z axis, radians). World z is up and objects rest on z = 0; the floor's top is
1 mm below, so that no object's base ties with it in the depth buffer (masks would then depend on
draw order).

From the original generator (Johnson et al., 2017, clevr-dataset-gen ``render_images.py``):

- Sizes r = 0.7 (large) and 0.35 (small): a sphere of radius r, a cylinder of radius r and
  height 2r, a cube of side sqrt(2) r (CLEVR divides r by sqrt(2) for cubes), so each object's
  footprint lies in a circle of radius r. Objects rest on the floor.
- Positions uniform in [-3, 3]^2, rotations uniform; footprints at least 0.25 apart.
- The colours are CLEVR's RGB values, used as linear base colours as in its Blender materials.
- Camera and lights at the base scene's positions, jittered uniformly by up to 0.5 m (camera) and
  1 m (each light) per coordinate.
- The camera is Blender's 35 mm lens on a 32 mm sensor at 480x320, and the image is Slot
  Attention's crop of it (rows 29-221, columns 64-256) resized to 128x128: one pinhole with
  f = 350 px and its principal point off-centre.

Choices of ours:

- The camera looks at the world origin. Directional lights from the three light positions
  towards the origin stand in for CLEVR's area lights (the raster backend has no area lights).
- The visibility minimum is counted in the final 128x128 image (the original's 200 pixels of
  480x320, times (2/3)^2 for the resize, is 89). An object under it gets a new position and the
  scene is checked again; a position is drawn again until the object's centre projects into the
  image. The original redraws the whole scene instead; we do so only when re-placing fails.
- Visibility is checked on the raster backend's instance map; with Cycles the stored mask is
  Cycles' own instance map (the two agree pixel for pixel, see `generators.render.cycles`).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache, lru_cache
from typing import Any, Literal, Self

import numpy as np

from generators.datasets import masks
from generators.errors import UsageError
from generators.features import Array
from generators.recipe import Sample
from generators.render import CYCLES_MAX_SAMPLES, render
from generators.rotations import rot_z
from generators.scene import Camera, Light, Scene, SceneObject, look_at, rigid

SHAPES = ("cube", "sphere", "cylinder")
SIZES = ("large", "small")
RADIUS = {"large": 0.7, "small": 0.35}
COLOURS = {"gray": (87, 87, 87), "red": (173, 35, 35), "blue": (42, 75, 215), "green": (29, 105, 20),
           "brown": (129, 74, 25), "purple": (129, 38, 192), "cyan": (41, 208, 208),
           "yellow": (255, 238, 51)}
MATERIALS = ("rubber", "metal")
MIN_OBJECTS = 3
PAPER_TRAIN_IMAGES = {4: 5_000, 6: 10_000, 10: 0}  # CLEVR10 is for evaluation only
PAPER_EVAL_IMAGES = 500  # test_ic, and val_ic where there is a training set

SIZE = 128
FOCAL = 35.0 / 32.0 * 480 * (SIZE / 192)  # 350 px: the lens at 480x320, times the crop's resize
PRINCIPAL = ((240 - 64) * SIZE / 192 - 0.5, (160 - 29) * SIZE / 192 - 0.5)  # OpenCV pixel centres
CAMERA = np.array([7.4811, -6.5076, 5.3437])
LIGHTS = ((np.array([6.4467, -2.9052, 4.2584]), 2.6),  # key
          (np.array([-4.6717, -4.0109, 3.0117]), 0.9),  # fill
          (np.array([-1.1685, 2.6460, 5.8165]), 1.4))  # back
AMBIENT = 0.3
CAMERA_JITTER, LIGHT_JITTER = 0.5, 1.0
AREA = 3.0  # positions in [-AREA, AREA]^2
MIN_GAP = 0.25  # between footprints
_PLACE_TRIES, _ROUNDS, _SCENE_TRIES = 100, 30, 100


@dataclass(frozen=True)
class ClevrConfig(masks.DiscoveryConfig):
    max_objects: Literal[4, 6, 10] = field(default=6, metadata={
        "help": "CLEVR4, CLEVR6 or CLEVR10: 3 to this many objects per scene"})
    train_images: int = field(default=200, metadata={
        "help": "training images (paper: 5,000 for CLEVR4, 10,000 for CLEVR6, none for CLEVR10)"})
    val_images: int = field(default=50, metadata={
        "help": "val_ic images, for model selection (paper: 500, none for CLEVR10)"})
    eval_images: int = field(default=50, metadata={"help": "test_ic images (paper: 500)"})
    min_visible_pixels: int = field(default=89, metadata={
        "help": "visible pixels each object keeps at 128x128, else it is re-placed", "min": 1})
    renderer: Literal["raster", "cycles"] = field(default="raster", metadata={"help": "render backend"})
    samples: int = field(default=128, metadata={"help": "Cycles samples per pixel (denoised)", "min": 1,
                                                "max": CYCLES_MAX_SAMPLES})
    images_per_shard: int = field(default=100, metadata={"help": "images per shard", "min": 1})

    PRESETS = {
        "tiny": {"train_images": 6, "val_images": 3, "eval_images": 3, "images_per_shard": 3},
        "small": {},
        "paper": {"eval_images": PAPER_EVAL_IMAGES, "renderer": "cycles"},  # train, val: see preset()
    }

    @classmethod
    def preset(cls, name: str, **overrides: Any) -> Self:
        """As `RecipeConfig.preset`; ``paper`` takes the thesis' training-set size of its CLEVR,
        and a val_ic set where it has a training set."""
        if name == "paper":
            train = PAPER_TRAIN_IMAGES.get(overrides.get("max_objects", 6), 0)
            overrides.setdefault("train_images", train)
            overrides.setdefault("val_images", PAPER_EVAL_IMAGES if train else 0)
        return super().preset(name, **overrides)

    def __post_init__(self) -> None:
        self.check_sizes()
        if not 1 <= self.min_visible_pixels <= SIZE * SIZE // (2 * self.max_objects):
            raise UsageError(f"--min-visible-pixels must be in [1, {SIZE * SIZE // (2 * self.max_objects)}], "
                             f"got {self.min_visible_pixels}")


@dataclass
class Thing:
    """One CLEVR object: its attributes, and where it stands."""

    shape: str
    size: str
    colour: str
    material: str
    rotation: float = 0.0
    xy: np.ndarray | None = None

    @property
    def radius(self) -> float:
        return RADIUS[self.size]

    @property
    def position(self) -> np.ndarray:
        return np.array([*self.xy, asset(self.shape, self.size, self.colour, self.material).extents[2] / 2])


@cache
def asset(shape: str, size: str, colour: str, material: str):
    """The mesh and material of one kind of object (96 kinds), the same Python object every time
    (the renderers cache meshes by object)."""
    from assets.procedural import primitives
    from assets.procedural.asset import Asset, Part, Symmetry
    from assets.procedural.materials import Material

    r = RADIUS[size]
    if shape == "cube":
        mesh, symmetry = primitives.box((np.sqrt(2) * r,) * 3), Symmetry.discrete("z", 4)
    elif shape == "sphere":
        mesh, symmetry = primitives.sphere(r, 32), Symmetry.continuous("z")
    else:
        mesh, symmetry = primitives.cylinder(r, 2 * r, 32), Symmetry.continuous("z")
    rgb = tuple(c / 255.0 for c in COLOURS[colour])
    finish = {"rubber": {"roughness": 0.9, "metallic": 0.0}, "metal": {"roughness": 0.25, "metallic": 1.0}}
    part = Part(shape, mesh, Material(rgb, **finish[material]))
    return Asset(shape, SHAPES.index(shape), 0, (part,), symmetry)


@lru_cache(maxsize=1)
def floor():
    from assets.procedural import primitives
    from assets.procedural.asset import Asset, Part, Symmetry
    from assets.procedural.materials import Material

    slab = primitives.translate(primitives.box((80.0, 80.0, 0.1)), (0.0, 0.0, -0.051))
    return Asset("floor", 0, 0, (Part("floor", slab, Material((0.3, 0.3, 0.3), roughness=0.8)),),
                 Symmetry.none())


def camera(eye: np.ndarray) -> Camera:
    K = np.array([[FOCAL, 0.0, PRINCIPAL[0]], [0.0, FOCAL, PRINCIPAL[1]], [0.0, 0.0, 1.0]])
    return Camera(K, SIZE, SIZE, look_at(eye, np.zeros(3)), znear=0.1, zfar=100.0)


def scene_of(cam: Camera, lights: list[Light], things: list[Thing]) -> Scene:
    """The scene of ``things`` (instance ids 1, 2, ... in order) on the floor (id 0, background)."""
    objects = [SceneObject(floor(), rigid(), 0)]
    for i, t in enumerate(things, start=1):
        objects.append(SceneObject(asset(t.shape, t.size, t.colour, t.material),
                                   rigid(rot_z(t.rotation), t.position), i))
    return Scene(cam, objects, lights, background=(0.5, 0.5, 0.5), ambient=AMBIENT)


def _draw_thing(rng: np.random.Generator) -> Thing:
    return Thing(SHAPES[rng.integers(len(SHAPES))], SIZES[rng.integers(len(SIZES))],
                 list(COLOURS)[rng.integers(len(COLOURS))], MATERIALS[rng.integers(len(MATERIALS))],
                 float(rng.uniform(0.0, 2.0 * np.pi)))


def _place(thing: Thing, others: list[Thing], cam: Camera, rng: np.random.Generator) -> bool:
    """Give ``thing`` a position apart from ``others`` whose centre projects into the image (False,
    and its position unchanged, if none was found)."""
    old = thing.xy
    for _ in range(_PLACE_TRIES):
        thing.xy = rng.uniform(-AREA, AREA, 2)
        if any(np.linalg.norm(thing.xy - o.xy) < thing.radius + o.radius + MIN_GAP for o in others):
            continue
        centre = thing.position
        if (cam.world_to_camera[:3, :3] @ centre + cam.world_to_camera[:3, 3])[2] <= 0:
            continue
        u, v = cam.project(centre[None])[0]
        if 0 <= u < SIZE and 0 <= v < SIZE:
            return True
    thing.xy = old
    return False


def _attempt(n: int, cam: Camera, lights: list[Light], min_pixels: int, rng: np.random.Generator
             ) -> tuple[Scene, list[Thing], Any] | None:
    things: list[Thing] = []
    for _ in range(n):
        things.append(_draw_thing(rng))
        if not _place(things[-1], things[:-1], cam, rng):
            return None
    scene = scene_of(cam, lights, things)

    def move(under: list[int]) -> None:
        for i in under:
            if _place(things[i], things[:i] + things[i + 1:], cam, rng):
                scene.objects[i + 1].pose[:3, 3] = things[i].position

    frames = masks.until_visible(scene, [cam], n, min_pixels, move, _ROUNDS)
    return None if frames is None else (scene, things, frames[0])


def draw_scene(config: ClevrConfig, rng: np.random.Generator) -> tuple[Scene, list[Thing], Any]:
    """A scene of CLEVR objects that all show enough pixels, and its raster frame."""
    n = int(rng.integers(MIN_OBJECTS, config.max_objects + 1))
    cam = camera(CAMERA + rng.uniform(-CAMERA_JITTER, CAMERA_JITTER, 3))
    lights = [Light("directional", p + rng.uniform(-LIGHT_JITTER, LIGHT_JITTER, 3), intensity=w)
              for p, w in LIGHTS]
    for _ in range(_SCENE_TRIES):
        drawn = _attempt(n, cam, lights, config.min_visible_pixels, rng)
        if drawn is not None:
            return drawn
    raise UsageError(f"cannot place {n} CLEVR objects with {config.min_visible_pixels} visible pixels each; "
                     "lower --min-visible-pixels")


class Clevr(masks.DiscoveryRecipe):
    name = "clevr"
    version = "2.0.0"
    description = "CLEVR4/6/10-style scenes of 3-10 objects with masks and attributes (RGB 128x128)"
    Config = ClevrConfig
    image_side = SIZE

    def scene_columns(self, config: ClevrConfig):
        m = config.max_objects
        return {
            **masks.camera_columns(),
            "shape": Array("int32", (m,)), "colour": Array("int32", (m,)), "size": Array("int32", (m,)),
            "material": Array("int32", (m,)),
            "position": Array("float64", (m, 3)), "rotation": Array("float64", (m,)),
        }

    def dirname(self, config: ClevrConfig, preset: str) -> str:
        return "-".join(str(p) for p in (f"clevr{config.max_objects}", preset) if p)

    def scene_rows(self, config: ClevrConfig, rng: np.random.Generator) -> Iterator[Sample]:
        m = config.max_objects
        scene, things, frame = draw_scene(config, rng)
        if config.renderer != "raster":
            frame = render(scene, config.renderer, samples=config.samples, denoise=True)
        yield {
            "image": frame.rgb, "mask": masks.label_map(frame.instance, len(things)),
            "num_objects": len(things), **masks.camera_values(scene.camera),
            "shape": masks.codes([t.shape for t in things], SHAPES, m),
            "colour": masks.codes([t.colour for t in things], list(COLOURS), m),
            "size": masks.codes([t.size for t in things], SIZES, m),
            "material": masks.codes([t.material for t in things], MATERIALS, m),
            "position": masks.padded([t.position for t in things], m),
            "rotation": masks.padded([t.rotation for t in things], m),
        }
