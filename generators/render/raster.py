"""The raster backend: pyrender offscreen over EGL (OSMesa as the fallback).

Milliseconds per frame on a CPU (Mesa llvmpipe), the GPU where there is one. One renderer per
process and frame size is kept alive (deleting one breaks the next EGL context in the process), and
the pyrender meshes of recently used assets are cached, since a dataset renders each object many
times. Visibility checks (amodal masks) always use this backend.
"""

from __future__ import annotations

import atexit
import contextlib
import os
from collections import OrderedDict

import numpy as np

from generators.scene import Frame, Scene

_GL_FLIP = np.diag([1.0, -1.0, -1.0, 1.0])  # OpenCV camera axes <-> OpenGL camera axes
_RENDERERS: dict[tuple[int, int], object] = {}
_MESHES: OrderedDict[int, tuple[object, list]] = OrderedDict()
_MESH_CACHE = 64


def _pyrender():
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    import pyrender

    return pyrender


def _renderer(width: int, height: int):
    if (width, height) not in _RENDERERS:
        if not _RENDERERS:
            atexit.register(_release)
        _RENDERERS[(width, height)] = _pyrender().OffscreenRenderer(width, height)
    return _RENDERERS[(width, height)]


def _release() -> None:
    """At exit only: free the GL contexts while the interpreter can still run their cleanup (else
    PyOpenGL prints noise at shutdown). The first delete terminates the shared EGL display, so the
    others may fail; the process is ending anyway."""
    while _RENDERERS:
        with contextlib.suppress(Exception):
            _RENDERERS.popitem()[1].delete()


def _part_meshes(asset) -> list:
    """pyrender meshes of an asset's parts (textured where the material has a pattern), cached."""
    key = id(asset)
    if key in _MESHES and _MESHES[key][0] is asset:
        _MESHES.move_to_end(key)
        return _MESHES[key][1]
    pyrender = _pyrender()
    from assets.procedural.textures import textured_mesh

    meshes = []
    for part in asset.parts:
        m = part.material
        if m.texture == "solid":
            # linear RGB, as pyrender decodes textures to linear too (and as Cycles shades)
            colour = (*m.color, 1.0)
            material = pyrender.MetallicRoughnessMaterial(
                baseColorFactor=colour, metallicFactor=m.metallic, roughnessFactor=m.roughness)
            meshes.append(pyrender.Mesh.from_trimesh(part.mesh, material=material, smooth=False))
        else:
            meshes.append(pyrender.Mesh.from_trimesh(textured_mesh(part.mesh, m), smooth=False))
    _MESHES[key] = (asset, meshes)
    while len(_MESHES) > _MESH_CACHE:
        _MESHES.popitem(last=False)
    return meshes


def _light_pose(direction: np.ndarray, position: np.ndarray) -> np.ndarray:
    """A pose whose -z axis points along ``direction`` (pyrender lights shine along -z)."""
    z = -direction / np.linalg.norm(direction)
    x = np.cross([0.0, 0.0, 1.0], z)
    if np.linalg.norm(x) < 1e-6:
        x = np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    pose[:3, 3] = position
    return pose


def _build(scene: Scene):
    pyrender = _pyrender()
    world = pyrender.Scene(bg_color=(0.0, 0.0, 0.0, 0.0), ambient_light=np.full(3, scene.ambient))
    nodes: list[list] = []
    for obj in scene.objects:
        nodes.append([world.add(mesh, pose=obj.pose) for mesh in _part_meshes(obj.asset)])
    cam = scene.camera
    K = cam.K
    # OpenCV puts pixel i's centre at coordinate i, OpenGL at i + 0.5: shift the principal point so
    # that a point K projects to u lands on the centre of pixel u.
    camera = pyrender.IntrinsicsCamera(K[0, 0], K[1, 1], K[0, 2] + 0.5, K[1, 2] + 0.5,
                                       znear=cam.znear, zfar=cam.zfar)
    world.add(camera, pose=np.linalg.inv(cam.world_to_camera) @ _GL_FLIP)
    for light in scene.lights:
        colour = np.asarray(light.color, float)
        if light.kind == "directional":
            node = pyrender.DirectionalLight(color=colour, intensity=light.intensity)
        elif light.kind == "point":
            node = pyrender.PointLight(color=colour, intensity=light.intensity)
        else:
            node = pyrender.SpotLight(color=colour, intensity=light.intensity,
                                      outer_cone_angle=light.spot_angle)
        world.add(node, pose=_light_pose(light.direction, np.asarray(light.position, float)))
    return world, nodes


def _composite(rgba: np.ndarray, background) -> tuple[np.ndarray, np.ndarray]:
    alpha = rgba[..., 3:4].astype(np.float32) / 255.0
    if isinstance(background, np.ndarray) and background.ndim == 3:
        bg = background[..., :3].astype(np.float32)
    else:
        bg = np.asarray(background, np.float32) * 255.0
    rgb = rgba[..., :3].astype(np.float32) * alpha + bg * (1.0 - alpha)
    return np.clip(rgb + 0.5, 0, 255).astype(np.uint8), rgba[..., 3].copy()


def render(scene: Scene, instances: bool = True) -> Frame:
    """Colour, depth and (unless ``instances=False``) the instance map of ``scene``."""
    pyrender = _pyrender()
    cam = scene.camera
    renderer = _renderer(cam.width, cam.height)
    world, nodes = _build(scene)
    rgba, depth = renderer.render(world, flags=pyrender.RenderFlags.RGBA)
    rgb, alpha = _composite(rgba, scene.background)
    instance = np.zeros((cam.height, cam.width), np.uint16)
    if instances and scene.objects:
        seg_map = {}
        for obj, part_nodes in zip(scene.objects, nodes, strict=True):
            code = obj.instance_id
            for node in part_nodes:
                seg_map[node] = (code & 255, (code >> 8) & 255, 0)
        seg, _ = renderer.render(world, flags=pyrender.RenderFlags.SEG, seg_node_map=seg_map)
        instance = seg[..., 0].astype(np.uint16) | (seg[..., 1].astype(np.uint16) << 8)
    return Frame(rgb=rgb, depth=depth.astype(np.float32), instance=instance, alpha=alpha)


def amodal_masks(scene: Scene) -> np.ndarray:
    """(N, H, W) bool: where each object would be seen if it were alone. Rendered with the same
    segmentation pass as the instance map, so that modal and amodal masks share their edges."""
    pyrender = _pyrender()
    cam = scene.camera
    renderer = _renderer(cam.width, cam.height)
    world, nodes = _build(scene)
    masks = np.zeros((len(scene.objects), cam.height, cam.width), bool)
    for i in range(len(scene.objects)):
        # only object i in the segmentation map: the others are drawn in black but still occlude,
        # so hide them (their meshes are shared through the cache: always restore)
        try:
            for j, part_nodes in enumerate(nodes):
                for node in part_nodes:
                    node.mesh.is_visible = i == j
            seg_map = {node: (255, 255, 255) for node in nodes[i]}
            seg, _ = renderer.render(world, flags=pyrender.RenderFlags.SEG, seg_node_map=seg_map)
        finally:
            for part_nodes in nodes:
                for node in part_nodes:
                    node.mesh.is_visible = True
        masks[i] = seg[..., 0] > 0
    return masks


def visibility(scene: Scene, frame: Frame | None = None) -> np.ndarray:
    """(N,) visible fraction of each object: modal pixels / amodal pixels (0 if off-screen)."""
    frame = frame if frame is not None else render(scene)
    amodal = amodal_masks(scene)
    out = np.zeros(len(scene.objects))
    for i, obj in enumerate(scene.objects):
        total = amodal[i].sum()
        out[i] = (frame.instance == obj.instance_id).sum() / total if total else 0.0
    return out
