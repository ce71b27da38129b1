"""The raster backend: pyrender offscreen over EGL (OSMesa as the fallback).

Milliseconds per frame on a CPU (Mesa llvmpipe), the GPU where there is one. Per process and frame
size there is one renderer and one persistent pyrender scene holding the meshes of recently used
assets: a frame only moves and shows the ones it needs, so nothing is uploaded twice (deleting a
renderer also breaks the next EGL context in the process, so they live until exit). The solid
parts of an asset are drawn as one vertex-coloured mesh, textured parts as their own meshes:
pyrender's cost is mostly per draw call. The camera and lights stay in place while frames ask for
the same ones; every node hangs from the root, so a node's world pose is its own matrix
(`_flat_scene`); and the forward pass is pyrender's with less Python per frame
(`generators.render.raster_pass`). Visibility checks (amodal masks) always use this backend.
"""

from __future__ import annotations

import atexit
import contextlib
import itertools
import os
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from generators.media import cv2  # OpenCV, imported after its EXR switch is set
from generators.render.raster_pass import lean_renderer_class
from generators.scene import Frame, Scene

_GL_FLIP = np.diag([1.0, -1.0, -1.0, 1.0])  # OpenCV camera axes <-> OpenGL camera axes
# Assets kept uploaded per context: more than a Distractor shard holds (40 objects), whose random
# distractors would otherwise evict and rebuild meshes; hidden nodes cost the lean pass next to nothing.
_ASSETS_PER_CONTEXT = 64


def _pyrender():
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    import pyrender

    return pyrender


def _flat_scene(pyrender):
    """A pyrender.Scene whose nodes all hang from the root, and which numbers them in the order they
    were added. pyrender's own ``get_pose`` walks the scene graph (networkx) on each of its several
    calls per node and frame, a tenth of a Distractor frame; here a node's world pose is its matrix,
    the same numbers without the walk. The numbers give the lean pass a draw order that does not
    depend on where nodes happen to sit in memory (see `generators.render.raster_pass`)."""

    class FlatScene(pyrender.Scene):
        def __init__(self, *args, **kwargs) -> None:
            self.added: dict = {}  # node -> its number, in the order of adding
            self._numbers = itertools.count()
            super().__init__(*args, **kwargs)

        def get_pose(self, node):
            return node.matrix

        def add_node(self, node, parent_node=None):
            if parent_node is not None:
                raise ValueError("the raster backend's scene is flat: nodes hang from the root")
            self.added[node] = next(self._numbers)
            return super().add_node(node)

        def remove_node(self, node):
            self.added.pop(node, None)
            return super().remove_node(node)

    return FlatScene(bg_color=(0.0, 0.0, 0.0, 0.0))


@dataclass
class _Context:
    renderer: object
    world: object  # the persistent pyrender scene (`_flat_scene`)
    camera: object | None = None
    camera_key: tuple | None = None  # what ``camera`` was made from: reused while it matches
    lights: list = field(default_factory=list)
    lights_key: tuple | None = None
    assets: OrderedDict = field(default_factory=OrderedDict)  # id(asset) -> (asset, meshes, nodes)


_CONTEXTS: dict[tuple[int, int], _Context] = {}


def _context(width: int, height: int) -> _Context:
    if (width, height) not in _CONTEXTS:
        pyrender = _pyrender()
        if not _CONTEXTS:
            atexit.register(_release)
        offscreen = pyrender.OffscreenRenderer(width, height)
        offscreen._renderer = lean_renderer_class(pyrender)(width, height)  # holds no GL state yet
        _CONTEXTS[(width, height)] = _Context(offscreen, _flat_scene(pyrender))
    return _CONTEXTS[(width, height)]


def _release() -> None:
    """At exit only: free the GL contexts while the interpreter can still run their cleanup (else
    PyOpenGL prints noise at shutdown). The first delete terminates the shared EGL display, so the
    others may fail; the process is ending anyway."""
    while _CONTEXTS:
        with contextlib.suppress(Exception):
            _CONTEXTS.popitem()[1].renderer.delete()


def _asset_meshes(asset) -> list:
    """pyrender meshes of an asset: its solid parts merged into one vertex-coloured mesh (linear
    RGB, as pyrender decodes textures to linear and as Cycles shades), each textured part alone."""
    import trimesh

    pyrender = _pyrender()
    from assets.procedural.textures import textured_mesh

    solid = [p for p in asset.parts if p.material.texture == "solid"]
    meshes = []
    if solid:
        pieces = []
        for part in solid:
            piece = part.mesh.copy()
            rgb = np.clip(np.asarray(part.material.color) * 255.0 + 0.5, 0, 255)
            rgba = np.tile(np.append(rgb, 255).astype(np.uint8), (len(piece.faces), 1))
            piece.visual = trimesh.visual.ColorVisuals(piece, face_colors=rgba)
            pieces.append(piece)
        merged = trimesh.util.concatenate(pieces) if len(pieces) > 1 else pieces[0]
        material = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=(1.0, 1.0, 1.0, 1.0),
            metallicFactor=float(np.median([p.material.metallic for p in solid])),
            roughnessFactor=float(np.median([p.material.roughness for p in solid])))
        mesh = pyrender.Mesh.from_trimesh(merged, smooth=False)  # a material here would drop the colours
        mesh.primitives[0].material = material
        meshes.append(mesh)
    for part in asset.parts:
        if part.material.texture != "solid":
            meshes.append(pyrender.Mesh.from_trimesh(textured_mesh(part.mesh, part.material), smooth=False))
    return meshes


def _nodes_for(ctx: _Context, asset, pose: np.ndarray, used: set[int]) -> list:
    """Nodes showing ``asset`` at ``pose``; a second use of one asset in a frame gets extra nodes."""
    key = id(asset)
    entry = ctx.assets.get(key)
    if entry is None or entry[0] is not asset:
        if entry is not None:
            _drop(ctx, key)
        meshes = _asset_meshes(asset)
        ctx.assets[key] = (asset, meshes, [ctx.world.add(m, pose=pose) for m in meshes])
        while len(ctx.assets) > _ASSETS_PER_CONTEXT:
            _drop(ctx, next(iter(ctx.assets)))
    ctx.assets.move_to_end(key)
    _, meshes, nodes = ctx.assets[key]
    if key in used:
        return [ctx.world.add(m, pose=pose, name="extra") for m in meshes]
    used.add(key)
    for node in nodes:
        ctx.world.set_pose(node, pose)
    return nodes


def _drop(ctx: _Context, key: int) -> None:
    for node in ctx.assets.pop(key)[2]:
        ctx.world.remove_node(node)


def _camera_to_world(world_to_camera: np.ndarray) -> np.ndarray:
    R, t = world_to_camera[:3, :3], world_to_camera[:3, 3]
    inverse = np.eye(4)
    inverse[:3, :3], inverse[:3, 3] = R.T, -R.T @ t
    return inverse


def _prepare(scene: Scene) -> tuple[_Context, list[list]]:
    """Point the persistent scene at ``scene``: camera, lights, and only its objects visible."""
    cam = scene.camera
    ctx = _context(cam.width, cam.height)
    world = ctx.world
    for node in [n for n in world.mesh_nodes if n.name == "extra"]:
        world.remove_node(node)
    for _, meshes, _ in ctx.assets.values():
        for mesh in meshes:
            mesh.is_visible = False
    used: set[int] = set()
    nodes = [_nodes_for(ctx, obj.asset, obj.pose, used) for obj in scene.objects]
    for part_nodes in nodes:
        for node in part_nodes:
            node.mesh.is_visible = True
    world.ambient_light = np.full(3, scene.ambient)
    _place_camera(ctx, cam)
    _place_lights(ctx, scene.lights)
    return ctx, nodes


def _place_camera(ctx: _Context, cam) -> None:
    """The scene's camera node for ``cam``, made again only when ``cam`` differs from the last."""
    pose = _camera_to_world(cam.world_to_camera) @ _GL_FLIP
    key = (cam.K.tobytes(), cam.znear, cam.zfar, pose.tobytes())
    if key == ctx.camera_key:
        return
    pyrender = _pyrender()
    if ctx.camera is not None:
        ctx.world.remove_node(ctx.camera)
    K = cam.K
    # OpenCV puts pixel i's centre at coordinate i, OpenGL at i + 0.5: shift the principal point so
    # that a point K projects to u lands on the centre of pixel u.
    camera = pyrender.IntrinsicsCamera(K[0, 0], K[1, 1], K[0, 2] + 0.5, K[1, 2] + 0.5,
                                       znear=cam.znear, zfar=cam.zfar)
    ctx.camera, ctx.camera_key = ctx.world.add(camera, pose=pose), key


def _place_lights(ctx: _Context, lights) -> None:
    """The scene's light nodes for ``lights``, made again only when they differ from the last."""
    key = tuple((light.kind, np.asarray(light.position, float).tobytes(),
                 np.asarray(light.target, float).tobytes(), np.asarray(light.color, float).tobytes(),
                 float(light.intensity), float(light.spot_angle)) for light in lights)
    if key == ctx.lights_key:
        return
    pyrender = _pyrender()
    for node in ctx.lights:
        ctx.world.remove_node(node)
    ctx.lights = []
    for light in lights:
        colour = np.asarray(light.color, float)
        if light.kind == "directional":
            source = pyrender.DirectionalLight(color=colour, intensity=light.intensity)
        elif light.kind == "point":
            source = pyrender.PointLight(color=colour, intensity=light.intensity)
        else:
            source = pyrender.SpotLight(color=colour, intensity=light.intensity,
                                        innerConeAngle=0.0, outerConeAngle=light.spot_angle)
        ctx.lights.append(ctx.world.add(source, pose=light.pose()))
    ctx.lights_key = key


def _composite(rgba: np.ndarray, background) -> tuple[np.ndarray, np.ndarray]:
    """pyrender's RGBA is premultiplied by coverage: out = rgb + background * (1 - alpha), rounded.
    Over white that is the integer sum rgb + 255 - alpha and over black rgb itself, so those two
    take OpenCV's saturating uint8 arithmetic, 20x faster than the float formula and the same bytes
    (checked for every colour and coverage in tests/generators/test_render_raster.py)."""
    if not (isinstance(background, np.ndarray) and background.ndim == 3):
        level = np.asarray(background, np.float32) * 255.0
        if level.shape == (3,) and (np.all(level == 255.0) or np.all(level == 0.0)):
            rgba = np.ascontiguousarray(rgba)
            alpha = cv2.extractChannel(rgba, 3)
            rgb = cv2.cvtColor(rgba, cv2.COLOR_RGBA2RGB)
            if level[0] == 255.0:
                rgb = cv2.add(rgb, cv2.cvtColor(cv2.bitwise_not(alpha), cv2.COLOR_GRAY2RGB))
            return rgb, alpha
    return _composite_float(rgba, background)


def _composite_float(rgba: np.ndarray, background) -> tuple[np.ndarray, np.ndarray]:
    alpha = rgba[..., 3:4].astype(np.float32) / 255.0
    if isinstance(background, np.ndarray) and background.ndim == 3:
        bg = background[..., :3].astype(np.float32)
    else:
        bg = np.asarray(background, np.float32) * 255.0
    rgb = rgba[..., :3].astype(np.float32) + bg * (1.0 - alpha)
    return np.clip(rgb + 0.5, 0, 255).astype(np.uint8), rgba[..., 3].copy()


def _segment_with_depth(ctx: _Context, nodes: list[list], codes: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """The instance map and the depth of the same (single-sample) pass: they agree pixel for pixel,
    where the colour pass's multisampled depth mixes surfaces along silhouettes."""
    pyrender = _pyrender()
    seg_map = {node: (c & 255, (c >> 8) & 255, 0) for part_nodes, c in zip(nodes, codes, strict=True)
               for node in part_nodes}
    seg, depth = ctx.renderer.render(ctx.world, flags=pyrender.RenderFlags.SEG, seg_node_map=seg_map)
    return seg[..., 0].astype(np.uint16) | (seg[..., 1].astype(np.uint16) << 8), depth


def _segment(ctx: _Context, nodes: list[list], codes: list[int]) -> np.ndarray:
    return _segment_with_depth(ctx, nodes, codes)[0]


def render(scene: Scene, instances: bool = True, depth: bool = True) -> Frame:
    """Colour, depth and (unless ``instances=False``) the instance map of ``scene``. With the
    instance map, depth comes from its pass (see `_segment_with_depth`): masks and depth agree.
    ``depth=False`` (with ``instances=False``) leaves depth out (None): the colour pass then skips
    reading it back."""
    pyrender = _pyrender()
    ctx, nodes = _prepare(scene)
    lean = ctx.renderer._renderer
    lean.read_depth = depth or instances
    try:
        rgba, z = ctx.renderer.render(ctx.world, flags=pyrender.RenderFlags.RGBA)
    finally:
        lean.read_depth = True
    rgb, alpha = _composite(rgba, scene.background)
    cam = scene.camera
    instance = np.zeros((cam.height, cam.width), np.uint16)
    if instances and scene.objects:
        instance, z = _segment_with_depth(ctx, nodes, [obj.instance_id for obj in scene.objects])
    return Frame(rgb=rgb, depth=None if z is None else z.astype(np.float32), instance=instance, alpha=alpha)


def instance_map(scene: Scene) -> np.ndarray:
    """(H, W) uint16 instance ids only (one segmentation pass, no colour): for cheap checks."""
    ctx, nodes = _prepare(scene)
    if not scene.objects:
        return np.zeros((scene.camera.height, scene.camera.width), np.uint16)
    return _segment(ctx, nodes, [obj.instance_id for obj in scene.objects])


def amodal_masks(scene: Scene) -> np.ndarray:
    """(N, H, W) bool: where each object would be seen if it were alone. Rendered with the same
    segmentation pass as the instance map, so that modal and amodal masks share their edges. Each
    object gets its own pass over a scene holding only it (an asset used twice in a scene shares
    its meshes between nodes, so hiding meshes cannot isolate one of them)."""
    cam = scene.camera
    masks = np.zeros((len(scene.objects), cam.height, cam.width), bool)
    for i, obj in enumerate(scene.objects):
        ctx, nodes = _prepare(Scene(cam, [obj], [], ambient=scene.ambient))
        masks[i] = _segment(ctx, nodes, [1]) > 0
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
