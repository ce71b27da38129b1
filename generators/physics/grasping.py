"""What both grasp simulators share: the overhead depth camera, antipodal candidates, crops, results.

Candidates follow DexNet 2.0's antipodal depth-image sampler: edge pixels are where the depth
gradient is large; a pair of edge pixels is a candidate when the line between them lies inside the
friction cone of both contact normals (the image-plane normals, from the gradient) and the pair
fits in the open gripper. The grasp depth is that of the fingertips: three quarters of the way from
the highest point between the contacts down to the table. Observations are GQ-CNN crops: a 96x96
window centred on the grasp, rotated so the grasp axis is horizontal, reduced to 32x32.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import cv2
import numpy as np

# The camera: 0.6 m above the table, looking straight down; 192x192 pixels of 2 mm at the table.
CAMERA_HEIGHT = 0.6
IMAGE_SIZE = 192
FOCAL = 300.0
# Camera-to-world rotation of the OpenCV camera: x right = world x, y down = world -y, z = world -z.
R_WORLD_CAMERA = np.diag([1.0, -1.0, -1.0])

# The gripper (both simulators): a parallel jaw opening to 9 cm, like a Franka hand.
MAX_OPENING = 0.09
FINGER_SIZE = (0.01, 0.02, 0.05)  # thickness along the closing axis, width, length (metres)
LIFT = 0.10  # metres
FRICTION_CONE = 0.5  # friction coefficient the sampler assumes (DexNet 2.0's default)
EDGE_GRADIENT = 0.004  # metres of depth per pixel that make an edge pixel
MIN_CLEARANCE = 0.003  # fingertips stay this far above the table

WINDOW = 96
CROP = 32


@dataclass(frozen=True)
class OverheadCamera:
    K: np.ndarray = field(default_factory=lambda: np.array(
        [[FOCAL, 0.0, (IMAGE_SIZE - 1) / 2], [0.0, FOCAL, (IMAGE_SIZE - 1) / 2], [0.0, 0.0, 1.0]]))
    size: int = IMAGE_SIZE
    height: float = CAMERA_HEIGHT

    @property
    def camera_to_world(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = R_WORLD_CAMERA
        T[:3, 3] = (0.0, 0.0, self.height)
        return T

    def rays(self, far: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """World-frame start and end of one ray per pixel centre (row-major), ends at z-depth far:
        a hit at fraction f along a ray lies at z-depth f * far."""
        v, u = np.mgrid[:self.size, :self.size].astype(np.float64)
        cam = np.stack([(u - self.K[0, 2]) / self.K[0, 0], (v - self.K[1, 2]) / self.K[1, 1],
                        np.ones_like(u)], -1).reshape(-1, 3)
        origin = np.array([0.0, 0.0, self.height])
        return np.broadcast_to(origin, cam.shape).copy(), origin + far * cam @ R_WORLD_CAMERA.T

    def to_world(self, u: float, v: float, depth: float) -> np.ndarray:
        cam = np.array([(u - self.K[0, 2]) * depth / self.K[0, 0], (v - self.K[1, 2]) * depth / self.K[1, 1],
                        depth])
        return R_WORLD_CAMERA @ cam + np.array([0.0, 0.0, self.height])

    def to_image(self, point: np.ndarray) -> tuple[float, float, float]:
        cam = R_WORLD_CAMERA.T @ (np.asarray(point, float) - np.array([0.0, 0.0, self.height]))
        return (self.K[0, 0] * cam[0] / cam[2] + self.K[0, 2], self.K[1, 1] * cam[1] / cam[2] + self.K[1, 2],
                float(cam[2]))


@dataclass(frozen=True)
class Grasp:
    """A planar parallel-jaw grasp: centre (u, v) in pixels, axis angle in the image (radians,
    from +u towards +v), fingertip depth z (camera frame, metres), contact width (metres)."""

    u: float
    v: float
    angle: float
    depth: float
    width: float

    def position(self, camera: OverheadCamera) -> np.ndarray:
        """The fingertip centre in the world."""
        return camera.to_world(self.u, self.v, self.depth)

    @property
    def yaw(self) -> float:
        """The grasp axis' angle about world z (the image's v axis points along world -y)."""
        return float(-self.angle)

    @classmethod
    def from_world(cls, camera: OverheadCamera, position: np.ndarray, yaw: float, width: float) -> Grasp:
        u, v, z = camera.to_image(position)
        return cls(u, v, float(-yaw), z, width)


@dataclass(frozen=True)
class GraspResult:
    success: bool
    lift_height: float  # rise of the object's centre of mass, metres
    slip: float  # motion of the grasped point relative to the fingers from closing to the end, metres
    rotation: float  # rotation of the object relative to the fingers over the same time, radians


class GraspSimulator(Protocol):
    """One object on the table and a gripper; the benchmark's closed loop calls `execute`."""

    camera: OverheadCamera

    def depth(self) -> np.ndarray: ...

    def execute(self, grasp: Grasp) -> GraspResult: ...


def edges(depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edge pixels (k, 2) as (u, v) and their outward image-plane normals (k, 2), from the
    gradients of the depth smoothed by a Gaussian of 1 pixel (DexNet's sampler does the same)."""
    smooth = cv2.GaussianBlur(depth.astype(np.float64), (0, 0), 1.0)
    gu = cv2.Sobel(smooth, cv2.CV_64F, 1, 0, ksize=3) / 8.0
    gv = cv2.Sobel(smooth, cv2.CV_64F, 0, 1, ksize=3) / 8.0
    mag = np.hypot(gu, gv)
    v, u = np.nonzero(mag > EDGE_GRADIENT)
    normals = np.column_stack([gu[v, u], gv[v, u]]) / mag[v, u, None]
    return np.column_stack([u, v]).astype(np.float64), normals


def sample_grasps(depth: np.ndarray, camera: OverheadCamera, count: int, rng: np.random.Generator,
                  friction: float = FRICTION_CONE, tries: int = 50) -> list[Grasp]:
    """``count`` antipodal grasps drawn uniformly: a random edge pixel, then a random partner among
    those that make the pair antipodal within the friction cone and fit in the gripper."""
    points, normals = edges(depth)
    if len(points) < 2:
        return []
    cos_cone = np.cos(np.arctan(friction))
    table = float(np.median(depth[[0, -1]]))  # the image border sees the table
    grasps: list[Grasp] = []
    for _ in range(count * tries):
        if len(grasps) == count:
            break
        i = int(rng.integers(len(points)))
        d = points - points[i]
        dist = np.hypot(d[:, 0], d[:, 1])
        with np.errstate(invalid="ignore", divide="ignore"):
            axis = d / dist[:, None]
        # The depth at an edge is the object's; the pixel scale there gives the metric width.
        z_edge = min(depth[int(points[i, 1]), int(points[i, 0])], table)
        width = dist * z_edge / camera.K[0, 0]
        ok = ((dist > 1) & (width < MAX_OPENING - 2 * FINGER_SIZE[0])
              & (axis @ normals[i] <= -cos_cone) & (np.sum(axis * normals, 1) >= cos_cone))
        partners = np.flatnonzero(ok)
        if not len(partners):
            continue
        j = int(partners[rng.integers(len(partners))])
        grasp = _grasp(depth, camera, points[i], points[j], table, float(width[j]))
        if grasp is not None:
            grasps.append(grasp)
    return grasps


def _grasp(depth: np.ndarray, camera: OverheadCamera, p: np.ndarray, q: np.ndarray, table: float,
           width: float) -> Grasp | None:
    n = int(np.ceil(np.hypot(*(q - p)))) + 1
    line = p + np.linspace(0, 1, n)[:, None] * (q - p)
    top = float(depth[line[:, 1].round().astype(int), line[:, 0].round().astype(int)].min())
    if table - top < 2 * MIN_CLEARANCE:
        return None
    z = min(top + 0.75 * (table - top), table - MIN_CLEARANCE)
    centre = (p + q) / 2
    d = q - p
    return Grasp(float(centre[0]), float(centre[1]), float(np.arctan2(d[1], d[0])), z, width)


def crop(depth: np.ndarray, grasp: Grasp) -> np.ndarray:
    """The GQ-CNN observation: a 96x96 window centred on the grasp, turned so that the grasp axis
    runs along +u, reduced to 32x32 (area averaging), float32 metres."""
    M = cv2.getRotationMatrix2D((grasp.u, grasp.v), np.degrees(grasp.angle), 1.0)
    M[:, 2] += (WINDOW - 1) / 2 - np.array([grasp.u, grasp.v])
    window = cv2.warpAffine(depth.astype(np.float32), M, (WINDOW, WINDOW), flags=cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_REPLICATE)
    return cv2.resize(window, (CROP, CROP), interpolation=cv2.INTER_AREA)


def grey(depth_crop: np.ndarray, table: float, span: float = 0.08) -> np.ndarray:
    """A uint8 picture of a crop for previews: height above the table, 0 to ``span`` metres."""
    return (np.clip((table - depth_crop) / span, 0, 1) * 255).round().astype(np.uint8)


def relative_motion(T_start: np.ndarray, T_end: np.ndarray, point: np.ndarray) -> tuple[float, float]:
    """Slip of ``point`` (object frame) and rotation angle between two object-in-gripper poses."""
    a = T_start[:3, :3] @ point + T_start[:3, 3]
    b = T_end[:3, :3] @ point + T_end[:3, 3]
    R = T_start[:3, :3].T @ T_end[:3, :3]
    angle = float(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)))
    return float(np.linalg.norm(b - a)), angle
