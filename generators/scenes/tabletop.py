"""Tabletop scenes: objects dropped onto the floor of a room, photographed within visibility bounds.

A scene has one queried object (index 0, instance id 1) and others around it. They are dropped
onto a textured floor (pybullet, convex hulls) and settled; the room (`generators.scenes.room`)
gets a size that fits them, one of its looks and 1-4 random lights. The camera sits on a shell
around the queried object (`Framing`: a distance in multiples of its diameter, an elevation above
the floor); the azimuth advances by one sector per image of the scene. A camera whose image does
not meet the bounds (the queried object's occluded and truncated fractions, its visible pixels)
is redrawn; a scene whose cameras keep missing them is rebuilt, with other objects.

Visibility is decided on the raster backend, cheap tests first (projected vertices, then two
segmentation passes), so that an expensive (Cycles) render is only made of an accepted camera.

`alone_shots` is the one-object case: an object in a random orientation alone in front of the
camera, over black, to be composited onto a photograph.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from generators import asset_source
from generators.compositing import BLACK
from generators.scene import Frame, Scene, SceneObject, intrinsics, rigid
from generators.scenes import room

if TYPE_CHECKING:
    from assets.procedural.asset import Asset
    from generators.render.visibility import Visibility

SIZE_STREAM = 7  # the per-object stream (assets.procedural.seeding) its tabletop diameter comes from


class SceneError(RuntimeError):
    """No scene met the bounds within the retries."""


@dataclass(frozen=True)
class Framing:
    """Where the camera of a tabletop image may be, and what its image must satisfy."""

    width: int
    height: int
    fov_y_deg: float  # vertical field of view
    distance: tuple[float, float]  # camera distance range, in diameters of the queried object
    elevation_deg: tuple[float, float]  # camera elevation range above the floor
    occlusion: tuple[float, float] = (0.0, 0.0)  # occluded fraction range of the queried object
    max_truncation: float = 0.0  # largest truncated fraction of the queried object
    min_visible_pixels: int = 64  # of the queried object
    camera_retries: int = 60  # camera draws per image before the scene is rebuilt
    scene_retries: int = 20  # scene rebuilds per image before giving up
    clearance: float = 0.0  # every object's vertices at least this far in front of the camera (m)

    @property
    def K(self) -> np.ndarray:
        return intrinsics(self.width, self.height, np.radians(self.fov_y_deg))

    def clear(self, cam, vertices: Sequence[np.ndarray]) -> bool:
        """Every vertex of every object (world coordinates) at least ``clearance`` in front of the
        camera: none crosses the camera plane or lies behind it, and the camera is outside all."""
        rot, shift = cam.world_to_camera[2, :3], cam.world_to_camera[2, 3]
        return all(float((v @ rot).min()) + shift >= self.clearance for v in vertices)

    @property
    def occluded(self) -> bool:
        """Whether the queried object is to be partly hidden (else: not at all)."""
        return self.occlusion[1] > 0

    def in_view(self, vis: Visibility) -> bool:
        """The queried object (index 0) is truncated at most so much, shows enough pixels and is
        not clipped by the depth range."""
        return bool(vis.truncation[0] <= self.max_truncation
                    and vis.modal_pixels[0] >= self.min_visible_pixels and not vis.clipped[0])

    def accepts(self, vis: Visibility) -> bool:
        """`in_view`, and occluded within the bounds."""
        lo, hi = self.occlusion
        return bool(lo <= vis.occlusion[0] <= hi) and self.in_view(vis)


@dataclass
class Shot:
    """An accepted image: the scene (the objects first, instance ids 1, 2, ...; then the room's
    floor and walls, id 0), its raster frame, the visibility of every object, and the camera draws
    rejected before it."""

    scene: Scene
    frame: Frame
    visibility: Visibility
    camera_retries: int


@lru_cache(maxsize=64)
def tabletop_asset(
    category: str, instance: int, seed: int, assets: str | None, diameter: tuple[float, float] | None
) -> Asset:
    """An object at tabletop size: rescaled uniformly to a diameter drawn from ``diameter`` (metres)
    per object (its own stream), or at its own size if ``diameter`` is None. The same Python
    object while cached, so that the raster backend's mesh cache hits."""
    asset = asset_source.make_object(category, instance, seed, assets)
    if diameter is None:
        return asset
    from assets.procedural.seeding import instance_rng

    target = float(instance_rng(category, instance, seed, SIZE_STREAM).uniform(*diameter))
    return asset.rescaled(target / asset.diameter)


def scene_shots(
    rng: np.random.Generator,
    draw_objects: Callable[[np.random.Generator], Sequence[Asset]],
    framing: Framing,
    want: int,
    sectors: int,
    room_seed: int,
) -> tuple[list[Asset], list[Shot], int]:
    """Up to ``want`` images of one scene around its queried object, and the scenes rebuilt.

    ``draw_objects(rng)`` gives the objects of a new scene, the queried one first; the camera of
    image v of a scene has an azimuth in sector v of ``sectors``. A scene whose objects do not
    separate, or in which no camera meets the bounds for the first image, is rebuilt (at most
    ``framing.scene_retries`` times, then `SceneError`); one that fails at a later image returns
    the images made so far (the caller asks a new scene for the rest).
    """
    from generators.physics.settle import settle

    rebuilt = 0
    while True:
        assets = list(draw_objects(rng))
        count = len(assets)
        radii = np.array([np.linalg.norm(a.extents) / 2 for a in assets])
        xy = np.zeros((count, 2))
        for k in range(1, count):
            # Occlusion needs neighbours close to the query; the unoccluded scenes spread out.
            gap = radii[0] * (rng.uniform(0.0, 0.3) if framing.occluded else rng.uniform(0.3, 2.0))
            angle = rng.uniform(0, 2 * np.pi)
            xy[k] = (radii[0] + radii[k] + gap) * np.array([np.cos(angle), np.sin(angle)])
        settled = settle(assets, xy, rng)
        if settled.penetration <= 0.005 * max(1.0, float(radii.max()) / 0.2):
            objects = [SceneObject(a, pose, k + 1) for k, (a, pose) in enumerate(zip(assets, settled.poses,
                                                                                      strict=True))]
            shots = _photograph(rng, objects, radii, framing, want, sectors, room_seed)
            if shots:
                return assets, shots, rebuilt
            problem = (f"no camera meets the bounds in {framing.scene_retries} scenes; "
                       "loosen the occlusion or truncation bounds")
        else:
            problem = "no settled scene without interpenetration"
        rebuilt += 1
        if rebuilt > framing.scene_retries:
            raise SceneError(problem)


def _photograph(
    rng: np.random.Generator,
    objects: list[SceneObject],
    radii: np.ndarray,
    framing: Framing,
    want: int,
    sectors: int,
    room_seed: int,
) -> list[Shot]:
    """The room and lights of settled ``objects``, and up to ``want`` accepted images of them."""
    from generators.render.raster import render as raster_render
    from generators.render.visibility import (
        may_occlude,
        occlusion_of,
        projected_inside,
        visibility,
        world_vertices,
    )

    K = framing.K
    far = framing.distance[1]
    centre = objects[0].pose[:3, 3] + objects[0].asset.bounds.mean(0)
    spread = float(np.linalg.norm(np.array([o.pose[:2, 3] for o in objects]), axis=1).max() + radii.max())
    half = room.room_size(max(4.0 * spread, 8.0 * radii[0] * far))
    look = int(rng.integers(room.LOOKS))
    static = room.room(half, half, look, room_seed)
    lights = room.random_lights(rng, np.array([centre[0], centre[1], 0.0]), 2.5 * radii[0] * far + spread)
    azimuth0 = rng.uniform(0, 2 * np.pi)
    vertices = [world_vertices(o) for o in objects]
    indices = list(range(len(objects)))
    lo, hi = framing.occlusion
    shots = []
    for v in range(want):
        search = CameraSearch(framing, rng, objects, radii, centre, v, sectors, azimuth0, K, 8.0 * half,
                              vertices)
        for tries in range(framing.camera_retries):
            cam = search.next()
            occ = None
            # Cheap tests first: projected vertices (truncation), then two segmentation passes
            # (occlusion); the full render and all masks only for a camera that passes them.
            if framing.clear(cam, vertices) and (framing.max_truncation > 0
                                                 or projected_inside(cam, vertices[0])):
                if may_occlude(cam, vertices, 0):
                    occ, visible = occlusion_of(Scene(cam, objects, []), 0)
                else:  # exactly 0: the full render below counts the visible pixels
                    occ, visible = 0.0, framing.min_visible_pixels
                if lo <= occ <= hi and visible >= framing.min_visible_pixels:
                    scene = Scene(cam, [*objects, *static], lights, ambient=0.25)
                    frame = raster_render(scene)
                    vis = visibility(scene, frame, indices)
                    if framing.accepts(vis):
                        shots.append(Shot(scene, frame, vis, tries))
                        break
            search.feedback(occ)
        else:
            return shots
    return shots


class CameraSearch:
    """Cameras on the shell around the queried object for image ``view`` of its scene.

    The azimuth advances by one sector per view. For occluded images, plain draws rarely land in a
    5-20% window (measured: 4% of them), so a draw instead looks past one neighbour (chosen with
    probability by size) from a low elevation, and `feedback` bisects the azimuth offset from that
    neighbour towards an occlusion target drawn uniformly in the window: occlusion falls from its
    value behind the neighbour to 0 at the edge of the angle the pair subtends. A draw whose first
    camera (straight behind the neighbour) is occluded less than the window's minimum, or any
    truncated camera, starts a new draw."""

    def __init__(
        self,
        framing: Framing,
        rng: np.random.Generator,
        objects: list[SceneObject],
        radii: np.ndarray,
        centre: np.ndarray,
        view: int,
        sectors: int,
        azimuth0: float,
        K: np.ndarray,
        zfar: float,
        vertices: Sequence[np.ndarray] = (),
    ) -> None:
        self.framing, self.rng, self.objects, self.radii, self.centre = framing, rng, objects, radii, centre
        self.view, self.sectors, self.azimuth0, self.K, self.zfar = view, sectors, azimuth0, K, zfar
        self.diameter = objects[0].asset.diameter
        self.vertices = np.concatenate(list(vertices)) if len(vertices) else np.zeros((0, 3))
        self.aim: dict | None = None

    def _camera(self, azimuth: float, elevation: float, distance: float, target: np.ndarray):
        """The shell camera; with a clearance, a distance that would leave a vertex nearer than
        the clearance (or behind the camera) is raised to the least that keeps every vertex clear,
        up to the framing's largest distance: a vertex's depth is the distance plus its offset
        from the target along the optical axis."""
        f = self.framing
        if f.clearance > 0 and len(self.vertices):
            back = np.array([np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth),
                             np.sin(elevation)])  # from the target towards the camera
            need = f.clearance + float(((self.vertices - target) @ back).max())
            if distance < need <= f.distance[1] * self.diameter:
                distance = need
        return room.shell_camera(self.K, f.width, f.height, target, distance, elevation, azimuth, self.zfar)

    def next(self):
        f, rng = self.framing, self.rng
        if self.aim is not None:
            a = self.aim
            return self._camera(
                a["base"] + a["sign"] * a["offset"], a["elevation"], a["distance"], a["target"]
            )
        low, high = f.elevation_deg
        distance = self.diameter * rng.uniform(*f.distance)
        target = self.centre + rng.normal(0, 0.1 * self.diameter, 3)
        if not f.occluded:
            sector = 2 * np.pi / self.sectors
            azimuth = self.azimuth0 + self.view * sector + rng.uniform(0, sector)
            return self._camera(azimuth, np.radians(rng.uniform(low, high)), distance, target)
        radii = self.radii
        centres = np.array([o.pose[:2, 3] for o in self.objects])
        gaps = np.linalg.norm(centres[1:] - centres[0], axis=1)
        # With a clearance, only a neighbour the camera can stand beyond (its far side nearer than the
        # largest camera distance) can be looked past; else any, and the draw fails.
        weights = radii[1:] * (gaps + radii[1:] + f.clearance <= f.distance[1] * self.diameter
                               if f.clearance > 0 else 1.0)
        weights = weights if weights.sum() > 0 else radii[1:]
        k = 1 + int(rng.choice(len(self.objects) - 1, p=weights / weights.sum()))
        offset = centres[k] - centres[0]
        self.aim = {
            "base": float(np.arctan2(offset[1], offset[0])),
            "sign": float(rng.choice([-1.0, 1.0])),
            "offset": 0.0,
            "lo": 0.0,
            "hi": float(np.arctan2(radii[0] + radii[k], max(np.linalg.norm(offset), 1e-6))),
            "goal": float(rng.uniform(*f.occlusion)),
            "steps": 0,
            "elevation": float(np.radians(rng.uniform(low, low + (high - low) / 3))),
            "distance": distance,
            "target": target,
        }
        return self.next()

    def feedback(self, occlusion: float | None) -> None:
        """The rejected camera's occlusion of the queried object (None: truncated)."""
        a = self.aim
        if a is None:
            return
        lo = self.framing.occlusion[0]
        a["steps"] += 1
        if occlusion is None or (a["steps"] == 1 and occlusion < lo) or a["steps"] >= 8:
            self.aim = None  # a new draw
            return
        if occlusion > a["goal"]:
            a["lo"] = a["offset"]
        else:
            a["hi"] = a["offset"]
        a["offset"] = 0.5 * (a["lo"] + a["hi"]) if a["steps"] > 1 or occlusion > a["goal"] else a["hi"]


def alone_shots(rng: np.random.Generator, asset: Asset, framing: Framing, want: int) -> Iterator[Shot]:
    """``want`` images of ``asset`` alone in a random orientation over black, each in view
    (`Framing.in_view`) within ``camera_retries * scene_retries`` draws, else `SceneError`."""
    from generators.render.raster import render as raster_render
    from generators.render.visibility import visibility, world_vertices
    from generators.rotations import random_rotation

    K = framing.K
    diameter = asset.diameter
    limit = framing.camera_retries * framing.scene_retries
    for _ in range(want):
        tries = 0
        while True:
            distance = diameter * rng.uniform(*framing.distance)
            cam = room.shell_camera(
                K,
                framing.width,
                framing.height,
                np.zeros(3),
                distance,
                np.radians(rng.uniform(*framing.elevation_deg)),
                rng.uniform(0, 2 * np.pi),
                zfar=10.0 * distance,
            )
            R = random_rotation(rng)
            offset = rng.normal(0, 0.1 * diameter, 3)
            obj = SceneObject(asset, rigid(R, offset - R @ asset.bounds.mean(0)), 1)
            lights = room.random_lights(rng, np.zeros(3), 2.0 * distance)
            scene = Scene(cam, [obj], lights, background=BLACK, ambient=0.3)
            frame = raster_render(scene)
            vis = visibility(scene, frame, [0])
            if framing.in_view(vis) and framing.clear(cam, [world_vertices(obj)]):
                break
            tries += 1
            if tries >= limit:
                raise SceneError("no camera meets the bounds")
        yield Shot(scene, frame, vis, tries)
