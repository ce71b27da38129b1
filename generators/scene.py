"""One backend-neutral description of what is in front of the camera.

A `Scene` is built once and handed to every renderer (raster, Cycles) and to the physics engines;
no backend keeps its own copy of poses. Conventions: metres and radians; world frame z up; the
camera is a pinhole in the OpenCV convention (x right, y down, z forward, K in pixels), placed by
``world_to_camera``. Object poses are object-to-world; `Scene.object_to_camera` gives the pose a
dataset stores.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np

if TYPE_CHECKING:  # trimesh behind it costs a second to import; listing recipes must stay instant
    from assets.procedural.asset import Asset


def rigid(R: np.ndarray | None = None, t: np.ndarray | None = None) -> np.ndarray:
    """A 4x4 transform from a rotation and a translation."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


Z_UP = (0.0, 0.0, 1.0)


def look_at(eye: np.ndarray, target: np.ndarray, up: tuple[float, float, float] = Z_UP) -> np.ndarray:
    """world_to_camera (OpenCV) of a camera at ``eye`` looking at ``target``."""
    up = np.asarray(up, float)
    forward = np.asarray(target, float) - np.asarray(eye, float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up)
    if np.linalg.norm(right) < 1e-9:  # looking straight up or down
        right = np.cross(forward, np.array([0.0, 1.0, 0.0]))
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    R_cw = np.stack([right, down, forward])  # rows: camera axes in world coordinates
    return rigid(R_cw, -R_cw @ np.asarray(eye, float))


def intrinsics(width: int, height: int, fov_y: float) -> np.ndarray:
    """K of a centred pinhole with vertical field of view ``fov_y`` (radians), square pixels."""
    f = 0.5 * height / np.tan(0.5 * fov_y)
    return np.array([[f, 0.0, width / 2.0], [0.0, f, height / 2.0], [0.0, 0.0, 1.0]])


@dataclass
class Camera:
    K: np.ndarray  # (3, 3) pixels
    width: int
    height: int
    world_to_camera: np.ndarray = field(default_factory=lambda: np.eye(4))  # OpenCV frame
    znear: float = 0.01
    zfar: float = 1000.0

    def project(self, points_world: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 2) pixel coordinates (u right, v down)."""
        cam = points_world @ self.world_to_camera[:3, :3].T + self.world_to_camera[:3, 3]
        uv = cam @ self.K.T
        return uv[:, :2] / uv[:, 2:3]


@dataclass
class SceneObject:
    asset: Asset
    pose: np.ndarray  # (4, 4) object-to-world
    instance_id: int  # 1, 2, ... in the instance map; 0 is the background


@dataclass
class Light:
    kind: Literal["directional", "point", "spot"]
    position: np.ndarray  # world; for directional lights, where it shines from
    target: np.ndarray = field(default_factory=lambda: np.zeros(3))
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)  # linear RGB
    intensity: float = 3.0  # directional: lux-like; point/spot: watts
    spot_angle: float = np.pi / 4  # spot: outer cone half-angle

    @property
    def direction(self) -> np.ndarray:
        d = np.asarray(self.target, float) - np.asarray(self.position, float)
        return d / np.linalg.norm(d)

    def pose(self) -> np.ndarray:
        """Light-to-world with the light's -z axis along `direction`, at `position`: how both
        pyrender and Blender orient their lights."""
        z = -self.direction
        x = np.cross([0.0, 0.0, 1.0], z)
        if np.linalg.norm(x) < 1e-6:
            x = np.array([1.0, 0.0, 0.0])
        x /= np.linalg.norm(x)
        return rigid(np.stack([x, np.cross(z, x), z], axis=1), np.asarray(self.position, float))


@dataclass
class Scene:
    camera: Camera
    objects: list[SceneObject] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    background: tuple[float, float, float] | np.ndarray = (0.0, 0.0, 0.0)  # colour or HxWx3 uint8 image
    ambient: float = 0.3

    def object_to_camera(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """(R, t) of object ``index`` in the OpenCV camera frame: what datasets store as the pose."""
        T = self.camera.world_to_camera @ self.objects[index].pose
        return T[:3, :3].copy(), T[:3, 3].copy()

    def project_origin(self, index: int) -> np.ndarray:
        """Pixel position of object ``index``'s canonical origin (its bbox centre)."""
        return self.camera.project(self.objects[index].pose[None, :3, 3])[0]


@dataclass
class Frame:
    """What a renderer returns. depth is z in the camera frame (metres), 0 where nothing is hit
    (None where the caller asked for no depth); instance holds `SceneObject.instance_id` per pixel
    (0: background)."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray | None  # (H, W) float32
    instance: np.ndarray  # (H, W) uint16
    alpha: np.ndarray | None = None  # (H, W) uint8 coverage of the objects, before the background
    normals: np.ndarray | None = None  # (H, W, 3) float32, camera frame
