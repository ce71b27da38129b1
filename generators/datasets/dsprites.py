"""Multi-dSprites (thesis, chapter 6): 2 to 5 coloured sprites on a coloured background, 64x64.

Each image holds 2 to 5 sprites (uniform), each a square, an ellipse or a heart (the shapes of
dSprites, Matthey et al., 2017) with a random colour, scale, position and rotation, painted one
after the other on a background of a random colour, so later sprites occlude earlier ones. Every
sprite keeps at least ``--min-visible-pixels`` pixels, else it is drawn again. 10,000 training
images (13,900 in the thesis' IODINE setting: ``--train-images 13900``) and 500 for evaluation,
and 500 val_ic images for model selection.
Pure numpy and OpenCV: no renderer, no camera.

Columns (see `generators.datasets.masks`): image, mask, num_objects, scene, background (RGB in
[0, 1]) and per sprite, in painting order (back to front, padded to ``max_sprites``): shape (code
into `SHAPES`), colour (RGB in [0, 1], exactly the painted uint8 values / 255), scale, position
(x, y of its centre, pixels, OpenCV: x right, y down, pixel centres at integers) and rotation
(radians, counter-clockwise on screen).

Choices the thesis leaves open:

- Scales uniform in [0.5, 1] and rotations uniform in [0, 2 pi), as dSprites' ranges (continuous
  here). At scale 1 a sprite's circumscribed circle has a diameter of 0.36 of the image; centres
  are uniform over the part of the image where a sprite of scale 1 lies wholly inside.
- The ellipse's axes are 1 : 0.5; the heart is the classic parametric curve, point down.
- Colours uniform in RGB; a sprite whose colour is within 0.25 (Euclidean, in [0, 1]^3) of the
  background's is given another, so that every sprite can be seen.
- Binary coverage, no anti-aliasing (as in dSprites): the image is exactly the colours of the
  label map, so the masks are exact.
- 2-5 sprites by default; the thesis runs K = 5 slots on MDS "since there are maximum 4 objects
  in each scene": ``--max-sprites 4`` makes that variant.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import cv2
import numpy as np

from generators.datasets import masks
from generators.errors import UsageError
from generators.features import Array
from generators.recipe import Sample

SHAPES = ("square", "ellipse", "heart")
SIZE = 64
SCALE_RANGE = (0.5, 1.0)
RADIUS = 0.18 * SIZE  # circumradius at scale 1, pixels
MIN_COLOUR_DISTANCE = 0.25
IODINE_TRAIN_IMAGES = 13_900
_SHIFT = 4  # sub-pixel bits of cv2.fillPoly
_TRIES = 1000


def _outline(shape: str) -> np.ndarray:
    """(N, 2) outline of a shape of circumradius 1 centred on the origin, y down."""
    t = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
    if shape == "square":
        a = np.pi / 4 + np.arange(4) * np.pi / 2
        return np.stack([np.cos(a), np.sin(a)], 1)
    if shape == "ellipse":
        return np.stack([np.cos(t), 0.5 * np.sin(t)], 1)
    x = 16 * np.sin(t) ** 3
    y = -(13 * np.cos(t) - 5 * np.cos(2 * t) - 2 * np.cos(3 * t) - np.cos(4 * t))
    xy = np.stack([x, y], 1)
    xy -= (xy.min(0) + xy.max(0)) / 2
    return xy / np.linalg.norm(xy, axis=1).max()


OUTLINES = {s: _outline(s) for s in SHAPES}


@dataclass(frozen=True)
class DSpritesConfig(masks.DiscoveryConfig):
    min_sprites: int = field(default=2, metadata={"help": "fewest sprites per image", "min": 1, "max": 10})
    max_sprites: int = field(default=5, metadata={"help": "most sprites per image", "min": 1, "max": 10})
    train_images: int = field(default=1000, metadata={
        "help": "training images (paper: 10,000; 13,900 for IODINE)"})
    val_images: int = field(default=100, metadata={"help": "val_ic images, for model selection (paper: 500)"})
    eval_images: int = field(default=100, metadata={"help": "test_ic images (paper: 500)"})
    min_visible_pixels: int = field(default=10, metadata={  # a small ellipse has about 50 pixels
        "help": "visible pixels each sprite keeps, else it is drawn again", "min": 1, "max": 40})
    images_per_shard: int = field(default=1000, metadata={"help": "images per shard", "min": 1})

    PRESETS = {
        "tiny": {"train_images": 12, "val_images": 6, "eval_images": 6, "images_per_shard": 6},
        "small": {},
        "paper": {"train_images": 10_000, "val_images": 500, "eval_images": 500},
    }

    def __post_init__(self) -> None:
        if not self.min_sprites <= self.max_sprites:
            raise UsageError(f"need --min-sprites <= --max-sprites, got {self.min_sprites} and "
                             f"{self.max_sprites}")
        self.check_sizes()


@dataclass
class Sprite:
    shape: str
    colour: np.ndarray  # uint8 RGB
    scale: float
    position: np.ndarray  # (x, y) pixels
    rotation: float

    def polygon(self) -> np.ndarray:
        c, s = np.cos(self.rotation), np.sin(self.rotation)
        # counter-clockwise on screen, whose y axis points down
        turn = np.array([[c, s], [-s, c]])
        return OUTLINES[self.shape] @ turn.T * (RADIUS * self.scale) + self.position


def _draw_sprite(rng: np.random.Generator, background: np.ndarray) -> Sprite:
    shape = SHAPES[rng.integers(len(SHAPES))]
    while True:
        colour = rng.integers(0, 256, 3).astype(np.uint8)
        if np.linalg.norm((colour.astype(float) - background) / 255.0) >= MIN_COLOUR_DISTANCE:
            break
    scale = float(rng.uniform(*SCALE_RANGE))
    position = rng.uniform(RADIUS - 0.5, SIZE - 0.5 - RADIUS, 2)
    return Sprite(shape, colour, scale, position, float(rng.uniform(0.0, 2.0 * np.pi)))


def paint(sprites: list[Sprite], background: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The image and its label map: sprite k (1-based) painted k-th, over the ones before it."""
    labels = np.zeros((SIZE, SIZE), np.uint8)
    for k, sprite in enumerate(sprites, start=1):
        points = np.round(sprite.polygon() * (1 << _SHIFT)).astype(np.int32)
        cv2.fillPoly(labels, [points], k, lineType=cv2.LINE_8, shift=_SHIFT)
    palette = np.vstack([background, *[s.colour for s in sprites]]).astype(np.uint8)
    return palette[labels], labels


def draw_image(config: DSpritesConfig, rng: np.random.Generator
               ) -> tuple[list[Sprite], np.ndarray, np.ndarray, np.ndarray]:
    """Sprites, background colour, image and label map, every sprite with enough visible pixels."""
    n = int(rng.integers(config.min_sprites, config.max_sprites + 1))
    background = rng.integers(0, 256, 3).astype(np.uint8)
    sprites = [_draw_sprite(rng, background) for _ in range(n)]
    for _ in range(_TRIES):
        image, labels = paint(sprites, background)
        under = np.flatnonzero(masks.pixel_counts(labels, n) < config.min_visible_pixels)
        if not under.size:
            return sprites, background, image, labels
        for i in under:
            sprites[i] = _draw_sprite(rng, background)
    raise UsageError(f"cannot paint {n} sprites with {config.min_visible_pixels} visible pixels each")


class DSprites(masks.DiscoveryRecipe):
    name = "dsprites"
    version = "2.0.0"
    description = "Multi-dSprites-style images: 2-5 occluding sprites with masks and attributes (RGB 64x64)"
    Config = DSpritesConfig
    image_side = SIZE

    def scene_columns(self, config: DSpritesConfig):
        m = config.max_sprites
        return {
            "background": Array("float64", (3,)),
            "shape": Array("int32", (m,)), "colour": Array("float64", (m, 3)),
            "scale": Array("float64", (m,)), "position": Array("float64", (m, 2)),
            "rotation": Array("float64", (m,)),
        }

    def scene_rows(self, config: DSpritesConfig, rng: np.random.Generator) -> Iterator[Sample]:
        m = config.max_sprites
        sprites, background, image, labels = draw_image(config, rng)
        yield {
            "image": image, "mask": labels, "num_objects": len(sprites), "background": background / 255.0,
            "shape": masks.codes([s.shape for s in sprites], SHAPES, m),
            "colour": masks.padded([s.colour / 255.0 for s in sprites], m),
            "scale": masks.padded([s.scale for s in sprites], m),
            "position": masks.padded([s.position for s in sprites], m),
            "rotation": masks.padded([s.rotation for s in sprites], m),
        }
