"""The raster backend against geometry computed by hand."""

import numpy as np
import pytest
import trimesh

from assets.procedural import make_object
from assets.procedural.asset import Asset, Part, Symmetry
from assets.procedural.materials import Material
from generators.render import raster
from generators.render.raster import amodal_masks, render, visibility
from generators.render.raster_pass import lean_renderer_class
from generators.scene import Camera, Light, Scene, SceneObject, intrinsics, look_at, rigid


def _cube(side: float, colour=(0.8, 0.2, 0.2)) -> Asset:
    part = Part("cube", trimesh.creation.box((side, side, side)), Material(colour))
    return Asset("cube", 0, 0, (part,), Symmetry.discrete("z", 4))


def _camera(size=128, fov=40.0, eye=(0.0, -1.0, 0.0)) -> Camera:
    # OpenCV camera at (0, -1, 0) looking at the origin along +y
    return Camera(intrinsics(size, size, np.radians(fov)), size, size, look_at(np.array(eye), np.zeros(3)))


def test_cube_depth_mask_and_projection_match_the_pinhole_model():
    cam = _camera()
    scene = Scene(cam, [SceneObject(_cube(0.2), rigid(), 1)], [Light("directional", np.array([0, -1, 1.0]))])
    frame = render(scene)
    f = cam.K[0, 0]
    assert frame.depth[64, 64] == pytest.approx(0.9, abs=1e-4)  # the front face is 0.1 m closer
    assert frame.depth[0, 0] == 0 and frame.instance[0, 0] == 0
    mask = frame.instance == 1
    ys, xs = np.nonzero(mask)
    half = f * 0.1 / 0.9  # the front face's half-width in pixels
    assert xs.min() == pytest.approx(64 - half, abs=1.0) and xs.max() == pytest.approx(64 + half, abs=1.0)
    assert (xs.mean(), ys.mean()) == pytest.approx(tuple(scene.project_origin(0)), abs=0.1)  # OpenCV centres
    assert frame.rgb[64, 64, 0] > frame.rgb[64, 64, 2] and frame.alpha[64, 64] == 255


def test_object_to_camera_pose_is_opencv():
    cam = _camera()
    scene = Scene(cam, [SceneObject(_cube(0.1), rigid(t=[0.1, 0.0, 0.05]), 1)])
    R, t = scene.object_to_camera(0)
    # world x is camera x (right), world z is camera -y (up), world y is camera z (forward)
    assert np.allclose(t, [0.1, -0.05, 1.0])
    ys, xs = np.nonzero(render(scene).instance == 1)
    u, v, _ = cam.K @ t / t[2]
    assert (xs.mean(), ys.mean()) == pytest.approx((u, v), abs=0.6)  # perspective shifts the centroid


def test_occlusion_instances_and_visibility():
    cam = _camera()
    front, back = SceneObject(_cube(0.15), rigid(t=[0.0, -0.3, 0.0]), 1), SceneObject(_cube(0.3), rigid(), 2)
    scene = Scene(cam, [front, back], [Light("point", np.array([0, -1, 0.5]))])
    frame = render(scene)
    assert set(np.unique(frame.instance)) == {0, 1, 2}
    amodal = amodal_masks(scene)
    assert amodal[1].sum() > (frame.instance == 2).sum()  # the back cube is partly hidden
    vis = visibility(scene, frame)
    assert vis[0] == pytest.approx(1.0, abs=0.01) and 0.2 < vis[1] < 0.9
    assert np.all(frame.instance[amodal[0]] == 1)


def test_background_image_is_composited_behind_objects():
    cam = _camera(size=64)
    background = np.zeros((64, 64, 3), np.uint8)
    background[..., 1] = 200
    scene = Scene(cam, [SceneObject(make_object("mug", 0, normalize=True), rigid(), 1)],
                  [Light("directional", np.array([0, -1, 1.0]))], background=background)
    frame = render(scene)
    assert np.array_equal(frame.rgb[0, 0], [0, 200, 0])
    assert frame.instance[32, 32] == 1 and not np.array_equal(frame.rgb[32, 32], [0, 200, 0])


def _two_objects_three_lights(size=96) -> Scene:
    cam = _camera(size=size, eye=(0.0, -1.5, 0.3))
    bottle = SceneObject(make_object("bottle", 0, normalize=True), rigid(t=[-0.25, 0.0, 0.0]), 1)
    cube = SceneObject(_cube(0.25, (0.2, 0.6, 0.3)), rigid(t=[0.25, 0.1, 0.0]), 2)
    lights = [Light("directional", np.array([0.5, -1, 1.0])), Light("point", np.array([0, -1, 0.5])),
              Light("spot", np.array([-0.5, -1.0, 0.8]), intensity=8.0)]
    return Scene(cam, [bottle, cube], lights, ambient=0.2)


def test_lean_pass_draws_what_pyrender_draws():
    """The lean forward pass (generators.render.raster_pass) against pyrender's own, on the same
    renderer and scene: colour, depth and segmentation, textured and solid parts, all light kinds."""
    pyrender = raster._pyrender()
    scene = _two_objects_three_lights()
    render(scene)  # the context exists and holds the meshes
    ctx, nodes = raster._prepare(scene)
    seg_map = {node: (7 * (i + 1), 0, 0) for i, part_nodes in enumerate(nodes) for node in part_nodes}
    renderer = ctx.renderer._renderer
    assert type(renderer).__name__ == "LeanRenderer"
    passes = ((pyrender.RenderFlags.RGBA, {}), (pyrender.RenderFlags.SEG, {"seg_node_map": seg_map}))
    for flags, kwargs in passes:
        lean_rgb, lean_depth = ctx.renderer.render(ctx.world, flags=flags, **kwargs)
        ctx.renderer._platform.make_current()
        own_rgb, own_depth = pyrender.Renderer._forward_pass(
            renderer, ctx.world, flags | pyrender.RenderFlags.OFFSCREEN, **kwargs)
        renderer._values.clear()  # pyrender's pass set uniforms behind the lean pass's cache
        assert np.array_equal(lean_rgb, own_rgb) and np.array_equal(lean_depth, own_depth)
        assert (lean_depth > 0).sum() > 500 and len(np.unique(lean_rgb[..., 0])) > 2


def test_lean_pass_sets_what_changed_between_frames():
    """The lean pass skips a uniform whose program holds its value already: frames of different
    scenes drawn one after another (camera, lights, ambient, poses and materials all change) equal
    pyrender's own pass on each scene, and the colour-only readback (depth=False) the full one."""
    pyrender = raster._pyrender()
    first = _two_objects_three_lights()
    second = _two_objects_three_lights()
    second.camera = _camera(size=96, eye=(0.3, -1.4, 0.5))
    second.lights = [Light("point", np.array([0.4, -1, 0.9]), intensity=5.0),
                     Light("directional", np.array([0, -1, 0.2]))]
    second.ambient = 0.35
    cube = SceneObject(_cube(0.3, (0.7, 0.7, 0.1)), rigid(t=[0.0, 0.1, 0.05]), 1)
    second.objects = [cube, first.objects[0]]
    flags = pyrender.RenderFlags.RGBA
    expected = []
    for scene in (first, second):
        render(scene)
        ctx, _ = raster._prepare(scene)
        ctx.renderer._platform.make_current()
        renderer = ctx.renderer._renderer
        own = pyrender.Renderer._forward_pass(renderer, ctx.world, flags | pyrender.RenderFlags.OFFSCREEN)
        expected.append(own)
        renderer._values.clear()
    assert not np.array_equal(expected[0][0], expected[1][0])
    for scene, (own_rgba, own_depth) in zip((first, second, first, second), expected * 2, strict=True):
        ctx, _ = raster._prepare(scene)
        rgba, depth = ctx.renderer.render(ctx.world, flags=flags)
        assert np.array_equal(rgba, own_rgba) and np.array_equal(depth, own_depth)
        full, colour_only = render(scene, instances=False), render(scene, instances=False, depth=False)
        assert colour_only.depth is None and full.depth is not None
        assert np.array_equal(colour_only.rgb, full.rgb) and np.array_equal(colour_only.alpha, full.alpha)


def test_parts_at_one_pose_are_drawn_in_the_order_they_were_added():
    """An object's parts share its pose, so pyrender's far-to-near sort ties on them; the lean pass
    breaks ties by the order the parts were added, not by where they sit in memory, so that a pixel
    where two parts meet at one depth is the same in every run."""
    sofa = make_object("sofa", 0, normalize=True)  # four textured parts, each its own mesh
    scene = Scene(_camera(size=64), [SceneObject(sofa, rigid(), 1)],
                  [Light("directional", np.array([0, -1, 1.0]))])
    ctx, nodes = raster._prepare(scene)
    assert len(nodes[0]) == 4
    order = lean_renderer_class(raster._pyrender())._visible_sorted(ctx.world)
    assert order == sorted(nodes[0], key=ctx.world.added.get)
    frame = render(scene)
    assert np.array_equal(render(scene).rgb, frame.rgb)


@pytest.mark.parametrize("background", [(1.0, 1.0, 1.0), (0.0, 0.0, 0.0)])
def test_composite_over_white_or_black_equals_the_float_formula_everywhere(background):
    """Every (colour, coverage) pair, as a 256x256 RGBA image: the fast integer path of
    raster._composite gives the float formula's bytes, and other backgrounds take the formula."""
    value, coverage = np.meshgrid(np.arange(256, dtype=np.uint8), np.arange(256, dtype=np.uint8))
    rgba = np.flip(np.stack([value, 255 - value, value // 2, coverage], -1), axis=0)  # flipped, as read back
    for bg in (background, (0.5, 0.5, 0.5)):
        fast, alpha = raster._composite(rgba, bg)
        slow, slow_alpha = raster._composite_float(rgba, bg)
        assert fast.dtype == np.uint8 and fast.shape == (256, 256, 3)
        assert np.array_equal(fast, slow) and np.array_equal(alpha, slow_alpha)
    white, black = raster._composite(rgba, (1.0, 1.0, 1.0))[0], raster._composite(rgba, (0.0, 0.0, 0.0))[0]
    assert not np.array_equal(white, black)
