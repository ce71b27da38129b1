"""The Cycles backend: Blender 5.0 as a Python module (bpy), physically based path tracing.

The same `Scene` as the raster backend, drawn with the same inputs: each part's trimesh mesh
(flat-shaded, as pyrender draws it), a Principled BSDF from its `Material` (linear base colour,
roughness, metallic) and, for patterned materials, the image `assets.procedural.textures.bake`
makes (sRGB) on the UVs of `uv_unwrap`. Colour, depth, instance ids and normals come back from one
multilayer EXR.

Choices that keep the two backends comparable:

- Pixel centres follow OpenCV, (u, v) = (i, j): Blender puts them at (i + 0.5, j + 0.5), so the
  principal point is shifted by half a pixel. Depth, object index and normals are sampled at the
  pixel centre (whatever the pixel filter, measured), so the instance map matches pyrender's
  segmentation pixel for pixel. Depth is z along the optical axis, not the distance.
- The film is always transparent and the background is composited in numpy afterwards ("over",
  in linear light), as the raster backend does; this is also what gives `Frame.alpha`. The world
  shader only lights the scene, with the uniform grey ``Scene.ambient`` that is pyrender's ambient.
- The pixel filter is a one-pixel box, so alpha is the fraction of the pixel the objects cover.
- Colour is encoded from the EXR's scene-linear values with the sRGB curve in numpy (what the
  'Standard' view transform, which is also set, does).
- Square pixels only (fx == fy): Blender 5.0 cannot write a multilayer EXR with a pixel aspect
  ratio other than 1, its only way to model fx != fy.

One Blender scene is kept per process and emptied of objects at each call (a few milliseconds; a
factory reset per call costs about 0.1 s a frame more, measured at 128x128), and the Blender
meshes, materials and texture images of recently used assets are kept, since a dataset renders each
object many times. bpy is not thread-safe: render from one thread per process. Blender's own output
(progress lines, "Saved:", device probing) is silenced at the file-descriptor level while it works.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
from collections import OrderedDict
from collections.abc import Iterator

import numpy as np

from generators.errors import UsageError
from generators.scene import Frame, Scene

DEVICES = ("auto", "cpu", "gpu")
_GPU_BACKENDS = ("OPTIX", "CUDA", "HIP", "ONEAPI", "METAL")
_GL_FLIP = np.diag([1.0, -1.0, -1.0, 1.0])  # OpenCV camera axes <-> Blender (OpenGL) camera axes
_SENSOR_WIDTH = 36.0  # mm; any value works, the focal length is derived from it
_BACKGROUND_DEPTH = 1e9  # Blender writes ~1e10 where a ray hits nothing
_CACHE = 64  # assets whose Blender meshes are kept

_STATE: dict[str, object] = {}  # "scene": pointer of the scene _setup made; "gpu": the GPU backend found
_ASSETS: OrderedDict[int, tuple[object, list]] = OrderedDict()  # id(asset) -> (asset, Blender meshes)


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Send whatever Blender prints (from C or Python) to /dev/null."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def _bpy():
    with _quiet():
        import bpy
    return bpy


def _setup(bpy) -> None:
    """Once per process: an empty factory scene with the settings that never change."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.seed = 0
    scene.cycles.pixel_filter_type = "BOX"
    scene.cycles.filter_width = 1.0
    scene.render.film_transparent = True
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    layer = scene.view_layers[0]
    layer.use_pass_combined = True
    layer.use_pass_z = True
    layer.use_pass_normal = True
    layer.use_pass_object_index = True
    settings = scene.render.image_settings
    settings.media_type = "MULTI_LAYER_IMAGE"  # Blender 5.0: before file_format, or it is refused
    settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.color_depth = "32"
    settings.exr_codec = "NONE"
    scene.world = bpy.data.worlds.new("ambient")  # Blender 5.0: worlds and materials come with node trees
    _ASSETS.clear()  # their Blender data went with the reset
    _STATE.clear()
    _STATE["scene"] = scene.as_pointer()


def _gpu_backend(bpy) -> str | None:
    """The first GPU compute backend with a device (all its devices enabled), else None."""
    if "gpu" not in _STATE:
        prefs = bpy.context.preferences.addons["cycles"].preferences
        found = None
        for backend in _GPU_BACKENDS:
            try:
                prefs.compute_device_type = backend
            except TypeError:  # not compiled into this build
                continue
            prefs.get_devices_for_type(backend)
            devices = [d for d in prefs.devices if d.type == backend]
            if devices:
                for d in prefs.devices:
                    d.use = d.type == backend
                found = backend
                break
        if found is None:
            prefs.compute_device_type = "NONE"
        _STATE["gpu"] = found
    return _STATE["gpu"]  # type: ignore[return-value]


def _clear(bpy) -> None:
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for collection in (bpy.data.cameras, bpy.data.lights):
        for block in list(collection):
            collection.remove(block)


def _image(bpy, material, name: str):
    """``bake(material)`` as a packed Blender image (sRGB bytes, as baked)."""
    from assets.procedural.textures import bake

    pixels = bake(material)[::-1]  # Blender's rows go bottom-up
    h, w = pixels.shape[:2]
    image = bpy.data.images.new(name, w, h, alpha=False)
    image.colorspace_settings.name = "sRGB"
    rgba = np.concatenate([pixels, np.full((h, w, 1), 255, np.uint8)], axis=2)
    image.pixels.foreach_set((rgba.astype(np.float32) / 255.0).ravel())  # stored back as the same bytes
    image.pack()  # a generated image is otherwise regenerated, blank, when Blender reloads it
    return image


def _material(bpy, material, name: str):
    """A Principled BSDF from a `Material`, its base colour from the baked image where patterned."""
    out = bpy.data.materials.new(name)
    nodes, links = out.node_tree.nodes, out.node_tree.links
    bsdf = nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*material.color, 1.0)  # linear, as Blender expects
    bsdf.inputs["Roughness"].default_value = material.roughness
    bsdf.inputs["Metallic"].default_value = material.metallic
    if material.texture != "solid":
        tex = nodes.new("ShaderNodeTexImage")
        tex.image = _image(bpy, material, name)
        tex.extension = "REPEAT"
        uv = nodes.new("ShaderNodeUVMap")
        uv.uv_map = "uv"
        links.new(uv.outputs["UV"], tex.inputs["Vector"])
        links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    return out


def _mesh(bpy, name: str, mesh, uv: np.ndarray | None):
    """A flat-shaded Blender mesh of a trimesh (and its per-vertex UVs)."""
    vertices = np.asarray(mesh.vertices, np.float32)
    faces = np.asarray(mesh.faces, np.int32)
    out = bpy.data.meshes.new(name)
    out.vertices.add(len(vertices))
    out.vertices.foreach_set("co", vertices.ravel())
    out.loops.add(faces.size)
    out.loops.foreach_set("vertex_index", faces.ravel())
    out.polygons.add(len(faces))
    out.polygons.foreach_set("loop_start", np.arange(0, faces.size, 3, dtype=np.int32))
    if uv is not None:
        layer = out.uv_layers.new(name="uv")
        layer.data.foreach_set("uv", np.asarray(uv, np.float32)[faces.ravel()].ravel())
    out.validate()  # Blender can crash on malformed meshes; a valid one is left as is
    out.update()
    out.shade_flat()  # as the raster backend draws parts (new meshes are smooth-shaded)
    return out


def _part_meshes(bpy, asset) -> list:
    """A Blender mesh, with its material, per part of ``asset``; cached like the raster backend's."""
    key = id(asset)
    if key in _ASSETS and _ASSETS[key][0] is asset:
        _ASSETS.move_to_end(key)
        return _ASSETS[key][1]
    from assets.procedural.textures import uv_unwrap

    if key in _ASSETS:  # a new asset at a recycled id
        _evict(bpy, _ASSETS.pop(key)[1])
    materials: dict = {}
    meshes = []
    for i, part in enumerate(asset.parts):
        mesh, uv = part.mesh, None
        if part.material.texture != "solid":
            mesh, uv = uv_unwrap(part.mesh, part.material)
        if part.material not in materials:
            materials[part.material] = _material(bpy, part.material, f"a{key}_m{len(materials)}")
        out = _mesh(bpy, f"a{key}_{i}", mesh, uv)
        out.materials.append(materials[part.material])
        meshes.append(out)
    _ASSETS[key] = (asset, meshes)
    while len(_ASSETS) > _CACHE:
        _evict(bpy, _ASSETS.popitem(last=False)[1][1])
    return meshes


def _evict(bpy, meshes: list) -> None:
    materials = {m.materials[0] for m in meshes}
    images = {node.image for m in materials for node in m.node_tree.nodes if node.type == "TEX_IMAGE"}
    for mesh in meshes:
        bpy.data.meshes.remove(mesh)
    for material in materials:
        bpy.data.materials.remove(material)
    for image in images:
        bpy.data.images.remove(image)


def _pose(obj, matrix: np.ndarray) -> None:
    from mathutils import Matrix

    obj.matrix_world = Matrix(np.asarray(matrix, float).tolist())


def _camera(bpy, scene: Scene) -> None:
    cam = scene.camera
    fx, fy, cx, cy = cam.K[0, 0], cam.K[1, 1], cam.K[0, 2], cam.K[1, 2]
    if not np.isclose(fx, fy, rtol=1e-6):
        # Blender models fx != fy with a pixel aspect ratio, and 5.0 fails to write a multilayer
        # EXR for any ratio other than 1.
        raise UsageError(f"the Cycles backend needs square pixels (fx == fy), got fx={fx:g}, fy={fy:g}")
    render = bpy.context.scene.render
    render.resolution_x, render.resolution_y = cam.width, cam.height
    data = bpy.data.cameras.new("camera")
    data.sensor_fit = "HORIZONTAL"
    data.sensor_width = _SENSOR_WIDTH
    data.lens = fx * _SENSOR_WIDTH / cam.width
    # Shifts are fractions of the larger image side. Blender puts pixel i's centre at i + 0.5 and
    # OpenCV at i: half a pixel more makes the two agree (and the instance maps match pyrender's).
    side = max(cam.width, cam.height)
    data.shift_x = -(cx + 0.5 - cam.width / 2.0) / side
    data.shift_y = (cy + 0.5 - cam.height / 2.0) / side
    data.clip_start, data.clip_end = cam.znear, cam.zfar
    obj = bpy.data.objects.new("camera", data)
    bpy.context.scene.collection.objects.link(obj)
    _pose(obj, np.linalg.inv(cam.world_to_camera) @ _GL_FLIP)
    bpy.context.scene.camera = obj


def _lights(bpy, scene: Scene) -> None:
    for i, light in enumerate(scene.lights):
        kind = {"directional": "SUN", "point": "POINT", "spot": "SPOT"}[light.kind]
        data = bpy.data.lights.new(f"light{i}", kind)
        data.color = light.color
        data.energy = light.intensity  # sun: W/m^2 (pyrender's directional intensity); others: W
        if kind != "SUN":
            data.shadow_soft_size = 0.0  # a point source, as in pyrender
        if kind == "SPOT":
            data.spot_size = 2.0 * light.spot_angle
            data.spot_blend = 1.0  # fall off from the axis to the edge (pyrender: inner cone 0)
        obj = bpy.data.objects.new(f"light{i}", data)
        bpy.context.scene.collection.objects.link(obj)
        _pose(obj, light.pose())


def _world(bpy, scene: Scene) -> None:
    background = bpy.context.scene.world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (scene.ambient, scene.ambient, scene.ambient, 1.0)
    background.inputs["Strength"].default_value = 1.0


def resolve_device(device: str = "auto") -> str:
    """What ``render(..., device=device)`` runs on: "cpu", or the GPU backend ("optix", "cuda", ...)."""
    if device not in DEVICES:
        raise UsageError(f"unknown Cycles device {device!r} (choose from: {', '.join(DEVICES)})")
    if device == "cpu":
        return "cpu"
    bpy = _bpy()
    with _quiet():
        backend = _gpu_backend(bpy)
    if backend is None and device == "gpu":
        raise UsageError("Cycles found no GPU (OptiX, CUDA, HIP, oneAPI or Metal); use device='cpu'")
    return backend.lower() if backend else "cpu"


def _read_exr(path: str) -> dict[str, np.ndarray]:
    """Pass name -> (H, W, C) float32 array, from Blender's multilayer EXR: one part per pass, its
    channels named "<view layer>.<pass>.<component>" (Combined.RGBA, Depth.Z, Normal.XYZ, ...)."""
    import OpenEXR

    passes: dict[str, dict[str, np.ndarray]] = {}
    with OpenEXR.File(path, separate_channels=True) as exr:
        for part in exr.parts:
            for name, channel in part.channels.items():
                *_, layer, component = name.split(".")
                passes.setdefault(layer, {})[component] = channel.pixels.copy()
    order = "RGBAXYZ"
    return {name: np.stack([c[k] for k in sorted(c, key=order.find)], axis=-1) for name, c in passes.items()}


def _srgb(linear: np.ndarray) -> np.ndarray:
    c = np.clip(linear, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def _linear(srgb: np.ndarray) -> np.ndarray:
    return np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)


def _frame(passes: dict[str, np.ndarray], scene: Scene) -> Frame:
    cam = scene.camera
    rgba = passes["Combined"]  # premultiplied, scene-linear
    alpha = np.clip(rgba[..., 3:4], 0.0, 1.0)
    if isinstance(scene.background, np.ndarray) and scene.background.ndim == 3:
        bg = scene.background[..., :3].astype(np.float64) / 255.0
    else:
        bg = np.broadcast_to(np.asarray(scene.background, np.float64), (cam.height, cam.width, 3))
    rgb = _srgb(rgba[..., :3] + _linear(bg) * (1.0 - alpha))  # "over", in linear light
    depth = passes["Depth"][..., 0]
    depth = np.where(depth < _BACKGROUND_DEPTH, depth, 0.0).astype(np.float32)
    instance = np.rint(passes["Object Index"][..., 0]).astype(np.uint16)
    normals = passes["Normal"][..., :3] @ cam.world_to_camera[:3, :3].T  # world -> OpenCV camera
    length = np.linalg.norm(normals, axis=-1, keepdims=True)
    normals = np.where((length > 1e-6) & (depth[..., None] > 0), normals / np.maximum(length, 1e-6), 0.0)
    return Frame(
        rgb=np.round(255.0 * rgb).astype(np.uint8),
        depth=depth,
        instance=instance,
        alpha=np.round(255.0 * alpha[..., 0]).astype(np.uint8),
        normals=normals.astype(np.float32),
    )


def _objects(bpy, scene: Scene) -> None:
    for obj in scene.objects:
        for j, mesh in enumerate(_part_meshes(bpy, obj.asset)):
            node = bpy.data.objects.new(f"o{obj.instance_id}_{j}", mesh)
            bpy.context.scene.collection.objects.link(node)
            node.pass_index = obj.instance_id  # the Object Index pass
            _pose(node, obj.pose)


def render(scene: Scene, samples: int = 16, denoise: bool = False, device: str = "auto") -> Frame:
    """Colour, depth, instance ids, coverage and camera-frame normals of ``scene``, path traced
    with ``samples`` samples per pixel (denoised by OpenImageDenoise if ``denoise``), on the GPU
    where ``device`` is "gpu" or "auto" finds one (OptiX, CUDA, ...), else on the CPU."""
    if samples < 1:
        raise UsageError(f"Cycles needs samples >= 1, got {samples!r}")
    bpy = _bpy()
    with _quiet(), tempfile.TemporaryDirectory(prefix="mvsuite-cycles-") as tmp:
        if _STATE.get("scene") != bpy.context.scene.as_pointer():  # first call, or bpy was reset
            _setup(bpy)
        settings = bpy.context.scene
        settings.cycles.device = "CPU" if resolve_device(device) == "cpu" else "GPU"
        _clear(bpy)
        settings.cycles.samples = samples
        settings.cycles.use_denoising = denoise
        _camera(bpy, scene)
        _lights(bpy, scene)
        _world(bpy, scene)
        _objects(bpy, scene)
        settings.render.filepath = os.path.join(tmp, "frame.exr")
        bpy.ops.render.render(write_still=True)
        passes = _read_exr(settings.render.filepath)
    return _frame(passes, scene)
