"""Distractor (thesis, chapter 3): find the queried object among two, predict its position.

Twelve categories: ten for training (20% of each category's objects held out for intra-category
evaluation) and sofa and vessel for cross-category evaluation only; 1000 objects per category and 36
grey 128x128 images per object. Each image holds the queried object and one distractor object, each
with a random azimuth and a random 2D position. The label is the queried object's centre in pixels
(the projection of its canonical origin); its mask centroid (coverage-weighted, sub-pixel) and the
distractor's identity, centre and pose are stored too.

Choices the thesis leaves open:

- The distractor of an image is drawn uniformly from the other objects of the same shard, which
  interleaves the categories of its split (so with 40 objects per shard, each of the ten training
  categories gives four). Distractors are thus "from all categories" of the split, and no object
  appears in two splits, not even as a distractor: a test_cc image pairs a sofa with a sofa or a
  vessel.
- Both objects stand upright at the same depth, seen from 30 degrees above the horizon, 4 m away
  (unit-diagonal objects; a bounding sphere spans about 0.4 of the image). Their bounding spheres
  lie wholly in the image and their projections never overlap, so the queried object is always
  fully visible and its silhouette is known from the renderer's coverage and geometry alone (no
  instance pass).
- Blank white background (the thesis does not say).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Literal

import cv2
import numpy as np

from generators import asset_source
from generators.compositing import coverage
from generators.datasets import turntable
from generators.errors import UsageError
from generators.features import Array, Image, Value
from generators.recipe import Recipe, RecipeConfig, Sample, ShardSpec
from generators.rotations import rot_z
from generators.splits import fraction_splits

ELEVATION = np.radians(30.0)
DEPTH = 4.0  # camera-frame depth of both objects' centres, metres
MARGIN = 1.02  # bounding spheres are kept this much apart and inside the image
_TRIES = 1000


@dataclass(frozen=True)
class DistractorConfig(RecipeConfig):
    train_categories: tuple[str, ...] = ("airplane", "bench", "cabinet", "car", "chair", "display",
                                         "lamp", "loudspeaker", "rifle", "table")
    test_categories: tuple[str, ...] = ("sofa", "vessel")
    objects_per_category: int = field(default=100, metadata={
        "help": "objects per category (paper: 1000; two or more: an image needs a distractor)", "min": 2})
    held_out: float = field(default=0.2, metadata={
        "help": "fraction of each training category's objects held out (half val_ic, half test_ic)",
        "min": 0.0, "below": 1.0})
    views: int = field(default=36, metadata={"help": "images per queried object", "min": 1})
    size: int = field(default=128, metadata={"help": "image side in pixels (grey)", "min": 32})
    renderer: Literal["raster", "cycles"] = field(default="raster", metadata={"help": "render backend"})
    assets: str | None = field(default=None, metadata={
        "help": "a folder of meshes (ShapeNetCore v2 or category/*.obj) instead of the procedural library"})
    asset_seed: int = field(default=0, metadata={"help": "seed of the procedural object library"})
    objects_per_shard: int = field(default=40, metadata={
        "help": "queried objects per shard; an image's distractor is another object of its shard", "min": 2})

    PRESETS = {
        "tiny": {"train_categories": ("car", "chair"), "test_categories": ("sofa",),
                 "objects_per_category": 6, "views": 2, "size": 64, "objects_per_shard": 6},
        "small": {},
        "paper": {"objects_per_category": 1000},
    }

    def __post_init__(self) -> None:
        asset_source.check_categories(self.train_categories, self.test_categories, self.assets)


def interleave(objects: list[tuple[str, int]]) -> list[tuple[str, int]]:
    """Objects ordered instance by instance across categories: (a, 0), (b, 0), (a, 1), (b, 1), ..."""
    order = {c: k for k, c in enumerate(dict.fromkeys(c for c, _ in objects))}
    return sorted(objects, key=lambda o: (o[1], order[o[0]]))


def balanced_chunks(items: list, size: int) -> list[tuple]:
    """As few consecutive groups of at most ``size`` as possible, their lengths differing by at
    most one (so that no shard is left with a single object and no distractor)."""
    n = -(-len(items) // size)
    bounds = np.linspace(0, len(items), n + 1).round().astype(int)
    return [tuple(items[a:b]) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


class Geometry:
    """The camera of one image size and what placing and masking need of it."""

    def __init__(self, size: int) -> None:
        self.camera = turntable.camera(size, DEPTH, ELEVATION)
        K = self.camera.K
        self.K_inv = np.linalg.inv(K)
        # A sphere of radius r centred at depth DEPTH lies inside the view frustum iff its centre
        # projects at least r * |(f, c)| / DEPTH pixels from each image edge (centred pinhole).
        self.margin = turntable.RADIUS * MARGIN * np.hypot(K[0, 0], K[0, 2]) / DEPTH
        if size - 2 * self.margin <= 0:
            raise UsageError(f"a {size}-pixel image is too small for the Distractor layout")
        v, u = np.mgrid[:size, :size]
        rays = np.stack([u, v, np.ones_like(u)], -1).reshape(-1, 3) @ self.K_inv.T
        self.rays = rays / np.linalg.norm(rays, axis=1, keepdims=True)  # pixel centres, (H*W, 3)
        self.u, self.v = u.reshape(-1).astype(np.float64), v.reshape(-1).astype(np.float64)
        self.size = size

    def positions(self, rng: np.random.Generator) -> np.ndarray:
        """(2, 3) camera-frame centres at depth DEPTH, uniform over the image where the bounding
        spheres lie wholly inside the view, drawn again until their projections are apart."""
        r = turntable.RADIUS * MARGIN
        for _ in range(_TRIES):
            uv = rng.uniform(self.margin, self.size - self.margin, (2, 2))
            t = DEPTH * np.column_stack([uv, np.ones(2)]) @ self.K_inv.T
            if self._apart(t[0], t[1], r):
                return t
        raise UsageError(f"cannot place two objects apart in a {self.size}-pixel image")

    @staticmethod
    def _apart(a: np.ndarray, b: np.ndarray, r: float) -> bool:
        na, nb = np.linalg.norm(a), np.linalg.norm(b)
        angle = np.arccos(np.clip(a @ b / (na * nb), -1.0, 1.0))
        return bool(angle > np.arcsin(r / na) + np.arcsin(r / nb))

    def centroid(self, coverage: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Centroid (u, v) of the silhouette of the object centred at ``t``, each pixel weighted by
        its coverage (sub-pixel accurate). Its pixels are those inside its bounding sphere's cone,
        which the other object's cone does not meet."""
        d = np.linalg.norm(t)
        cone = self.rays @ (t / d) > np.cos(np.arcsin(turntable.RADIUS * MARGIN / d))
        weight = np.where(cone, coverage.reshape(-1), 0).astype(np.float64)
        total = weight.sum()
        if total == 0:
            return np.full(2, np.nan)
        return np.array([weight @ self.u, weight @ self.v]) / total

    def project(self, t: np.ndarray) -> np.ndarray:
        uvw = self.camera.K @ t
        return uvw[:2] / uvw[2]


class Distractor(Recipe):
    name = "distractor"
    version = "1.0.0"
    description = "Find the queried object next to a distractor and predict its centre (grey 128x128)"
    Config = DistractorConfig

    def features(self, config: DistractorConfig):
        return {
            "image": Image(1),
            "centre": Array("float64", (2,)),  # the label: queried object's origin, pixels (u, v)
            "mask_centroid": Array("float64", (2,)),
            "category": Value("string"), "object": Value("int64"), "view": Value("int64"),
            "azimuth": Value("float64"),
            "R": Array("float64", (3, 3)), "t": Array("float64", (3,)), "K": Array("float64", (3, 3)),
            "distractor_category": Value("string"), "distractor_object": Value("int64"),
            "distractor_centre": Array("float64", (2,)),
            "distractor_R": Array("float64", (3, 3)), "distractor_t": Array("float64", (3,)),
        }

    def splits(self, config: DistractorConfig) -> dict[str, list[tuple[str, int]]]:
        return fraction_splits(config.train_categories, config.test_categories,
                               config.objects_per_category, config.held_out)

    def num_rows(self, config: DistractorConfig) -> int:
        categories = len(config.train_categories) + len(config.test_categories)
        return categories * config.objects_per_category * config.views

    def plan(self, config: DistractorConfig) -> list[ShardSpec]:
        asset_source.check_assets(config.assets, dict.fromkeys(
            (*config.train_categories, *config.test_categories), config.objects_per_category))
        specs = []
        for split, objects in self.splits(config).items():
            if len(objects) < 2:
                raise UsageError(f"split {split} has one object and so no distractor; "
                                 "raise --objects-per-category")
            for group in balanced_chunks(interleave(objects), config.objects_per_shard):
                specs.append(ShardSpec(split, len(group) * config.views, group))
        return specs

    def make_shard(self, config: DistractorConfig, spec: ShardSpec, rng: np.random.Generator
                   ) -> Iterator[Sample]:
        geo = Geometry(config.size)
        cam = geo.camera
        scene = turntable.studio(cam)
        C = cam.world_to_camera[:3, :3]
        K = cam.K.copy()
        objects = list(spec.payload)
        assets = [turntable.load_asset(c, i, config.asset_seed, config.assets) for c, i in objects]
        for q, obj_rng in enumerate(rng.spawn(len(objects))):
            category, instance = objects[q]
            for view in range(config.views):
                d = int(obj_rng.integers(len(objects) - 1))
                d += int(d >= q)  # any other object of the shard
                azimuths = obj_rng.uniform(0.0, 2.0 * np.pi, 2)
                t = geo.positions(obj_rng)
                R = [C @ rot_z(a) for a in azimuths]
                scene.objects = [turntable.place(cam, assets[q], R[0], t[0], 1),
                                 turntable.place(cam, assets[d], R[1], t[1], 2)]
                frame = turntable.draw(scene, config.renderer)
                yield {
                    "image": turntable.grey(frame.rgb),
                    "centre": geo.project(t[0]),
                    "mask_centroid": geo.centroid(coverage(frame), t[0]),
                    "category": category, "object": instance, "view": view,
                    "azimuth": azimuths[0], "R": R[0], "t": t[0], "K": K,
                    "distractor_category": objects[d][0], "distractor_object": objects[d][1],
                    "distractor_centre": geo.project(t[1]), "distractor_R": R[1], "distractor_t": t[1],
                }

    def caption(self, row: Sample) -> str:
        return f"{row.get('category', '')} {row.get('object', '')} +{row.get('distractor_category', '')}"

    def annotate(self, image: np.ndarray, row: Sample) -> np.ndarray:
        if "centre" in row:  # a green dot at the target, drawn with 2 bits of subpixel precision
            x, y = (int(round(4 * v)) for v in row["centre"])
            radius = 4 * max(2, image.shape[0] // 40)
            cv2.circle(image, (x, y), radius, (0, 200, 0), -1, cv2.LINE_AA, shift=2)
        return image
