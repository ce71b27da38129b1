"""What the image-regression recipes share: normalised objects on a turntable in front of one camera.

The recipes (distractor, shapenet1d, shapenet2d, pascal1d) describe content; this module holds the
studio they render it in:

- Objects are library instances (or meshes from ``--assets DIR``) scaled to a unit bounding-box
  diagonal, so their bounding sphere has radius 0.5 about the canonical origin.
- World z is up. The camera looks at the world origin from ``distance`` metres at ``elevation``
  above the horizon, from the +x side, so an object at azimuth 0 shows its front (canonical +x).
- Azimuth is a rotation of the object about its up axis (world z), counter-clockwise seen from
  above. Stored poses are object-to-camera (OpenCV), as everywhere in mvsuite.
- Two lights fixed in the world (a key light from the upper left of the camera and a fill from
  the right) and some ambient light, so shading turns with the object.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from generators import asset_source
from generators.render import render
from generators.rotations import rot_z
from generators.scene import Camera, Frame, Light, Scene, SceneObject, intrinsics, look_at, rigid

if TYPE_CHECKING:  # trimesh behind it is slow to import; `mvgen list` must stay instant
    from assets.procedural.asset import Asset

FOV_DEG = 35.0  # vertical (= horizontal) field of view of the square images
RADIUS = 0.5  # bounding-sphere radius of a unit-diagonal object about its bbox centre
DISTANCE = 1.8  # camera to object centre in the pose sets: the bounding sphere just fits the view
WHITE = (1.0, 1.0, 1.0)
_LIGHTS = (
    Light("directional", np.array([2.0, 1.5, 3.0]), intensity=3.0),
    Light("directional", np.array([1.0, -2.0, 0.5]), intensity=1.2),
)
_AMBIENT = 0.35


@lru_cache(maxsize=96)
def load_asset(category: str, instance: int, seed: int, assets: str | None = None) -> Asset:
    """A unit-diagonal object, the same Python object on every call while cached, so that the
    raster backend's per-asset mesh cache hits for all views of it."""
    return asset_source.make_object(category, instance, seed, assets, normalize=True)


def camera(size: int, distance: float, elevation: float) -> Camera:
    """The studio camera: square ``size`` pixels, looking at the origin (see the module docstring)."""
    eye = distance * np.array([np.cos(elevation), 0.0, np.sin(elevation)])
    K = intrinsics(size, size, np.radians(FOV_DEG))
    return Camera(K, size, size, look_at(eye, np.zeros(3)), znear=0.05, zfar=4.0 * distance + 10.0)


def studio(cam: Camera, background=WHITE) -> Scene:
    """An empty scene with the studio lights; recipes set ``scene.objects`` per image."""
    return Scene(cam, [], list(_LIGHTS), background=background, ambient=_AMBIENT)


def place(cam: Camera, asset: Asset, R: np.ndarray, t: np.ndarray, instance_id: int = 1) -> SceneObject:
    """The scene object whose object-to-camera pose is (R, t)."""
    R_cw, t_cw = cam.world_to_camera[:3, :3], cam.world_to_camera[:3, 3]
    # The rigid inverse by hand: np.linalg.inv wakes OpenBLAS threads, slow next to llvmpipe's.
    return SceneObject(asset, rigid(R_cw.T @ R, R_cw.T @ (t - t_cw)), instance_id)


def draw(scene: Scene, renderer: str) -> Frame:
    """Render without the instance pass and the depth readback on the raster backend (the recipes
    get their masks from the coverage, `generators.compositing.coverage`, and geometry)."""
    if renderer == "raster":
        return render(scene, renderer, instances=False, depth=False)
    return render(scene, renderer)


def grey(rgb: np.ndarray) -> np.ndarray:
    """ITU-R 601 luma of sRGB uint8 pixels (what PIL's "L" mode gives), in integer arithmetic."""
    weighted = rgb.astype(np.uint32) @ np.array([19595, 38470, 7471], np.uint32)
    return ((weighted + 32768) >> 16).astype(np.uint8)


@dataclass(frozen=True)
class View:
    """One rendering of a turntable object, angles relative to the object's canonical pose."""

    category: str
    instance: int
    index: int
    azimuth: float  # radians, about the object's up axis
    elevation: float  # radians, of the camera above the canonical view
    R: np.ndarray  # object-to-camera
    t: np.ndarray
    K: np.ndarray
    canonical_R: np.ndarray  # object-to-camera rotation of the canonical view (azimuth = elevation = 0)
    frame: Frame


def orbit(
    objects: Sequence[tuple[str, int]], config, rng: np.random.Generator,
    angles: Callable[[np.random.Generator], tuple[float, float]], base_elevation: float = 0.0,
    background=WHITE,
) -> Iterator[tuple[View, np.random.Generator]]:
    """``config.views`` renderings of each object, with the object's own random stream.

    Each object gets a random canonical azimuth in [0, 2*pi): its canonical view is the camera at
    ``base_elevation`` with the object turned by that azimuth. A view draws (azimuth, elevation)
    with ``angles`` from the object's stream, turns the object by the canonical azimuth plus
    ``azimuth`` and raises the camera by ``elevation``. The stream is yielded too, for anything
    else a recipe draws per view (a background).
    """
    size = config.size
    base = camera(size, DISTANCE, base_elevation)
    scene = studio(base, background)
    for (category, instance), obj_rng in zip(objects, rng.spawn(len(objects)), strict=True):
        asset = load_asset(category, instance, config.asset_seed, config.assets)
        canonical = obj_rng.uniform(0.0, 2.0 * np.pi)
        canonical_R = base.world_to_camera[:3, :3] @ rot_z(canonical)
        for index in range(config.views):
            azimuth, elevation = angles(obj_rng)
            scene.camera = camera(size, DISTANCE, base_elevation + elevation) if elevation else base
            scene.objects = [SceneObject(asset, rigid(rot_z(canonical + azimuth)), 1)]
            frame = draw(scene, config.renderer)
            R, t = scene.object_to_camera(0)
            yield View(category, instance, index, azimuth, elevation, R, t, scene.camera.K.copy(),
                       canonical_R, frame), obj_rng
