"""Modal and amodal masks, occlusion and truncation, from the raster backend (before any
expensive render).

For each object of interest:

- ``modal``: its pixels in the instance map of the whole scene (what is seen);
- ``amodal``: its pixels inside the image if it were alone (everything else removed);
- ``amodal_canvas``: the same on a canvas ``1 + 2 * PAD`` times the image's size with the same
  focal length and the image in its middle, i.e. how much of the object there is to see at all.

occlusion = 1 - modal / amodal and truncation = 1 - amodal / amodal_canvas, kept separate (BOP's
``visib_fract`` = modal / amodal_canvas mixes them). An object whose projected vertices all fall
inside the image is not truncated and needs no canvas pass; the others get one, at a fixed canvas
size, so the GL context is made once per image size. An object larger than the canvas counts only
the part on the canvas (its truncation is a lower bound then; `Visibility.clipped` says so).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from generators.scene import Camera, Frame, Scene

PAD = 1.0  # canvas margin on each side, in image widths / heights


@dataclass
class Visibility:
    modal: np.ndarray  # (N, H, W) bool
    amodal: np.ndarray  # (N, H, W) bool
    amodal_pixels: np.ndarray  # (N,) amodal pixel count inside the image
    canvas_pixels: np.ndarray  # (N,) amodal pixel count on the large canvas
    clipped: np.ndarray  # (N,) bool: the object reaches past the large canvas too
    canvas_boxes: np.ndarray  # (N, 4) x, y, w, h of the whole amodal mask, image pixel coordinates

    @property
    def modal_pixels(self) -> np.ndarray:
        return self.modal.reshape(len(self.modal), -1).sum(1)

    @property
    def occlusion(self) -> np.ndarray:
        return np.where(
            self.amodal_pixels > 0, 1.0 - self.modal_pixels / np.maximum(self.amodal_pixels, 1), 1.0
        )

    @property
    def truncation(self) -> np.ndarray:
        return np.where(
            self.canvas_pixels > 0, 1.0 - self.amodal_pixels / np.maximum(self.canvas_pixels, 1), 1.0
        )


def canvas_camera(cam: Camera, pad: float = PAD) -> tuple[Camera, int, int]:
    """The large-canvas camera, and the (x, y) offset of the image inside it."""
    dx, dy = int(round(pad * cam.width)), int(round(pad * cam.height))
    K = cam.K.copy()
    K[0, 2] += dx
    K[1, 2] += dy
    return (
        Camera(K, cam.width + 2 * dx, cam.height + 2 * dy, cam.world_to_camera, cam.znear, cam.zfar),
        dx,
        dy,
    )


def projected_inside(cam: Camera, vertices_world: np.ndarray) -> bool:
    """Whether every vertex projects into the image (in front of the camera): not truncated."""
    z = vertices_world @ cam.world_to_camera[2, :3] + cam.world_to_camera[2, 3]
    if (z <= cam.znear).any():
        return False
    uv = cam.project(vertices_world)
    # Pixel centres at integers: a vertex within half a pixel of the border is still inside.
    return bool(
        (uv[:, 0] >= -0.5).all()
        and (uv[:, 0] <= cam.width - 0.5).all()
        and (uv[:, 1] >= -0.5).all()
        and (uv[:, 1] <= cam.height - 0.5).all()
    )


def world_vertices(obj) -> np.ndarray:
    return np.asarray(obj.asset.mesh.vertices) @ obj.pose[:3, :3].T + obj.pose[:3, 3]


def may_occlude(cam: Camera, vertices: list[np.ndarray], index: int) -> bool:
    """False only if nothing can hide object ``index``: no other object's projected bounding box
    overlaps its own with any of its vertices nearer than its farthest one (a necessary condition
    for occlusion, from vertex projections, no rendering). Conservative near the camera."""

    def extent(v: np.ndarray):
        z = v @ cam.world_to_camera[2, :3] + cam.world_to_camera[2, 3]
        if (z <= cam.znear).any():
            return None
        uv = cam.project(v)
        return uv.min(0), uv.max(0), float(z.min()), float(z.max())

    mine = extent(vertices[index])
    if mine is None:
        return True
    for k, v in enumerate(vertices):
        if k == index:
            continue
        other = extent(v)
        if other is None:
            return True
        overlap = (other[0] <= mine[1]).all() and (mine[0] <= other[1]).all()
        if overlap and other[2] < mine[3]:
            return True
    return False


def occlusion_of(scene: Scene, index: int) -> tuple[float, int]:
    """(occlusion, visible pixels) of one object, from two segmentation passes: the cheap test a
    camera draw gets before the full render and `visibility`."""
    from generators.render.raster import amodal_masks, instance_map

    obj = scene.objects[index]
    visible = int((instance_map(scene) == obj.instance_id).sum())
    alone = int(amodal_masks(Scene(scene.camera, [obj], [], ambient=scene.ambient))[0].sum())
    return (1.0 - visible / alone if alone else 1.0), visible


def visibility(scene: Scene, frame: Frame, indices: list[int]) -> Visibility:
    """Masks and fractions of ``scene.objects[i]`` for ``i in indices``, from the raster ``frame``
    of the whole scene (its instance map gives the modal masks)."""
    from generators.render.raster import amodal_masks

    cam = scene.camera
    objects = [scene.objects[i] for i in indices]
    modal = np.stack([frame.instance == obj.instance_id for obj in objects])
    amodal = amodal_masks(Scene(cam, objects, [], ambient=scene.ambient))
    amodal_pixels = amodal.reshape(len(objects), -1).sum(1).astype(np.int64)
    canvas_pixels = amodal_pixels.copy()  # the canvas passes below replace those of cut objects
    clipped = np.zeros(len(objects), bool)
    boxes = np.array([mask_box(m) for m in amodal], np.int64).reshape(len(objects), 4)
    outside = []
    for k, obj in enumerate(objects):
        if not projected_inside(cam, world_vertices(obj)):
            outside.append(k)
    if outside:
        big, dx, dy = canvas_camera(cam)
        masks = amodal_masks(Scene(big, [objects[k] for k in outside], [], ambient=scene.ambient))
        for k, mask in zip(outside, masks, strict=True):
            canvas_pixels[k] = int(mask.sum())
            boxes[k] = mask_box(mask, dx, dy)
            border = np.concatenate([mask[0], mask[-1], mask[:, 0], mask[:, -1]])
            clipped[k] = bool(border.any())
    return Visibility(modal, amodal, amodal_pixels, np.maximum(canvas_pixels, amodal_pixels), clipped, boxes)


def mask_box(mask: np.ndarray, dx: int = 0, dy: int = 0) -> list[int]:
    """x, y, w, h of a mask's pixels, shifted by (-dx, -dy); -1s if empty. bop_toolkit's convention
    (``misc.calc_2d_bbox``): w = x_max - x_min and h = y_max - y_min over the pixel indices, so a
    one-pixel mask has w = h = 0."""
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return [-1, -1, -1, -1]
    return [
        int(xs.min()) - dx,
        int(ys.min()) - dy,
        int(xs.max() - xs.min()),
        int(ys.max() - ys.min()),
    ]
