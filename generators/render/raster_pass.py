"""The raster backend's forward pass: pyrender's, with its per-frame Python work cut down.

On Mesa llvmpipe a small frame costs more in pyrender's Python than in drawing: its forward pass
sorts every mesh node of the scene (hidden ones too), sets the camera and all the lighting uniforms
again for each primitive, and looks each uniform's location up again on each call. `LeanRenderer`
draws the same primitives with the same programs, uniform values and GL state, in pyrender's order
made deterministic (`_visible_sorted`), so its frames are pyrender's. But it sorts only the visible
nodes, binds the camera and lights once per program and frame, remembers uniform locations, and
skips the context update while the scene holds the same meshes. A uniform is set only when its
value differs from the one its program holds (GL keeps a program's uniforms between draws and
frames), and a colour pass can skip the depth readback (`read_depth`). What it does not cover
(shadows, more lights than a program holds, normals passes, depth-only) goes to pyrender's own pass.
"""

from __future__ import annotations

import functools
import sys
import weakref

import numpy as np


@functools.cache
def lean_renderer_class(pyrender):
    """The `LeanRenderer` class for an imported ``pyrender`` (imported late: the GL platform is
    chosen by an environment variable read at import)."""
    from OpenGL import GL
    from pyrender.constants import MAX_N_LIGHTS, ProgramFlags, RenderFlags, TexFlags

    flags_covered = RenderFlags.OFFSCREEN | RenderFlags.RGBA | RenderFlags.SEG
    textures = ((TexFlags.NORMAL, "normalTexture", "normal_texture"),  # in pyrender's binding order
                (TexFlags.OCCLUSION, "occlusionTexture", "occlusion_texture"),
                (TexFlags.EMISSIVE, "emissiveTexture", "emissive_texture"),
                (TexFlags.BASE_COLOR, "baseColorTexture", "base_color_texture"),
                (TexFlags.METALLIC_ROUGHNESS, "metallicRoughnessTexture", "metallic_roughness_texture"),
                (TexFlags.DIFFUSE, "diffuseTexture", "diffuse_texture"),
                (TexFlags.SPECULAR_GLOSSINESS, "specularGlossinessTexture", "specular_glossiness_texture"))
    uniform_vectors = {2: GL.glUniform2fv, 3: GL.glUniform3fv, 4: GL.glUniform4fv}

    class LeanRenderer(pyrender.Renderer):
        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            self._locations: dict[tuple[int, str], int] = {}
            self._values: dict[tuple[int, int], bytes] = {}  # (program, location) -> value it holds
            self._programs: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # primitive -> programs
            # False: a colour pass returns (colour, None), without blitting and reading back depth
            self.read_depth = True

        def _update_context(self, scene, flags):
            """Skipped while the scene holds the same meshes and no shadows are asked for: then
            pyrender's update (which gathers every material's textures again) changes nothing."""
            if flags & flags_covered == flags and scene.meshes == self._meshes:
                return
            super()._update_context(scene, flags)

        def _forward_pass(self, scene, flags, seg_node_map=None):
            lights = (scene.directional_light_nodes, scene.spot_light_nodes, scene.point_light_nodes)
            if flags & ~flags_covered or any(len(nodes) > MAX_N_LIGHTS for nodes in lights):
                self._values.clear()  # pyrender's pass sets uniforms behind the cache's back
                return super()._forward_pass(scene, flags, seg_node_map)
            seg = bool(flags & RenderFlags.SEG)
            seg_node_map = seg_node_map or {}
            self._configure_forward_pass_viewport(flags)
            GL.glClearColor(*((0.0, 0.0, 0.0, 1.0) if seg else scene.bg_color))
            GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
            (GL.glDisable if seg else GL.glEnable)(GL.GL_MULTISAMPLE)
            V, P = self._get_camera_matrices(scene)
            cam_pos = scene.get_pose(scene.main_camera_node)[:3, 3]
            bound: set[int] = set()  # programs whose camera and lights this pass has set
            program = None
            for node in self._visible_sorted(scene):
                if seg and node not in seg_node_map:
                    continue
                if seg:
                    color = seg_node_map[node]
                    color = (np.repeat(color, 3) if not isinstance(color, (list, tuple, np.ndarray))
                             else np.asanyarray(color)) / 255.0
                for primitive in node.mesh.primitives:
                    program = self._program(primitive, flags)
                    program._bind()
                    if id(program) not in bound:
                        bound.add(id(program))
                        self._set(program, "V", V)
                        self._set(program, "P", P)
                        self._set(program, "cam_pos", cam_pos)
                        if not seg:
                            self._set_lights(scene, program)
                    if seg:
                        self._set(program, "color", color)
                    self._draw(primitive, scene.get_pose(node), program, seg)
                    self._reset_active_textures()
            if program is not None:
                program._unbind()
            GL.glFlush()
            return self._read_main_framebuffer(scene, flags)

        def _read_main_framebuffer(self, scene, flags):
            """pyrender's readback, without the depth buffer's blit and read when ``read_depth`` is
            off and this is a colour pass: the colour is resolved and read exactly as pyrender does."""
            colour_only = not (self.read_depth or flags & (RenderFlags.DEPTH_ONLY | RenderFlags.SEG))
            if not colour_only or sys.platform == "darwin":
                return super()._read_main_framebuffer(scene, flags)
            width, height = self._main_fb_dims
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb_ms)
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self._main_fb)
            GL.glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL.GL_COLOR_BUFFER_BIT,
                                 GL.GL_LINEAR)
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb)
            layout, channels = (GL.GL_RGBA, 4) if flags & RenderFlags.RGBA else (GL.GL_RGB, 3)
            pixels = GL.glReadPixels(0, 0, width, height, layout, GL.GL_UNSIGNED_BYTE)
            return np.flip(np.frombuffer(pixels, np.uint8).reshape(height, width, channels), axis=0), None

        def _program(self, primitive, flags):
            """pyrender's program for ``primitive`` under ``flags``, looked up once: a primitive's
            buffers and material, which choose it, do not change once it is drawn."""
            programs = self._programs.setdefault(primitive, {})
            if flags not in programs:
                programs[flags] = self._get_primitive_program(primitive, flags, ProgramFlags.USE_MATERIAL)
            return programs[flags]

        @staticmethod
        def _visible_sorted(scene) -> list:
            """The visible mesh nodes in pyrender's order, solid then transparent, far to near, and
            nodes at the same distance (the parts of one object) in the order they were added.
            pyrender leaves those in the order of a set of nodes, which follows their memory
            addresses: where two parts of an object meet at the same depth, the first drawn wins the
            depth test, so a pixel here and there changed from one run to the next."""
            cam = scene.get_pose(scene.main_camera_node)[:3, 3]
            added = getattr(scene, "added", {})
            visible = [n for n in scene.mesh_nodes if n.mesh.is_visible]
            order = []
            for transparent in (False, True):
                group = [n for n in visible if n.mesh.is_transparent == transparent]
                group.sort(key=lambda n: (-np.linalg.norm(scene.get_pose(n)[:3, 3] - cam), added.get(n, 0)))
                order += group
            return order

        def _set(self, program, name: str, value) -> None:
            """``program.set_uniform`` for the types this pass sets, with the location remembered and
            the call skipped when the program holds that value already; like pyrender, a name the
            program does not use is skipped."""
            key = (id(program), name)
            loc = self._locations.get(key)
            if loc is None:
                loc = self._locations[key] = GL.glGetUniformLocation(program._program_id, name)
            if loc == -1:
                return
            if isinstance(value, np.ndarray):
                value = value.astype(np.float32)
                held = value.tobytes()
            elif isinstance(value, (float, int)):
                held = (type(value), value)
            else:  # pyrender skips other scalar types
                return
            slot = (key[0], loc)
            if self._values.get(slot) == held:
                return
            self._values[slot] = held
            if isinstance(value, np.ndarray) and value.ndim == 2:
                GL.glUniformMatrix4fv(loc, 1, GL.GL_TRUE, value)
            elif isinstance(value, np.ndarray):
                uniform_vectors[value.shape[0]](loc, 1, value)
            elif isinstance(value, float):
                GL.glUniform1f(loc, value)
            else:
                GL.glUniform1i(loc, value)

        def _set_lights(self, scene, program) -> None:
            """pyrender's `_bind_lighting` without shadows, for at most MAX_N_LIGHTS of each kind, the
            lights of a kind in a fixed order."""
            self._set(program, "ambient_light", np.asarray(scene.ambient_light))
            self._set(program, "n_directional_lights", len(scene.directional_light_nodes))
            self._set(program, "n_spot_lights", len(scene.spot_light_nodes))
            self._set(program, "n_point_lights", len(scene.point_light_nodes))
            counts = {"point": 0, "spot": 0, "directional": 0}
            added = getattr(scene, "added", {})
            # In the order of adding: pyrender walks a set, whose order follows memory addresses, and
            # the shader sums the lights in index order, so the last bit of a pixel changed between runs.
            for node in sorted(scene.light_nodes, key=lambda n: added.get(n, 0)):
                light, pose = node.light, scene.get_pose(node)
                if isinstance(light, pyrender.PointLight):
                    base = f"point_lights[{counts['point']}]."
                    counts["point"] += 1
                    self._set(program, base + "position", pose[:3, 3])
                elif isinstance(light, pyrender.SpotLight):
                    base = f"spot_lights[{counts['spot']}]."
                    counts["spot"] += 1
                    scale = 1.0 / max(0.001, np.cos(light.innerConeAngle) - np.cos(light.outerConeAngle))
                    self._set(program, base + "direction", -pose[:3, 2])
                    self._set(program, base + "position", pose[:3, 3])
                    self._set(program, base + "light_angle_scale", scale)
                    self._set(program, base + "light_angle_offset", -np.cos(light.outerConeAngle) * scale)
                else:
                    base = f"directional_lights[{counts['directional']}]."
                    counts["directional"] += 1
                    self._set(program, base + "direction", -pose[:3, 2])
                self._set(program, base + "color", light.color)
                self._set(program, base + "intensity", light.intensity)

        def _draw(self, primitive, pose, program, seg: bool) -> None:
            """pyrender's `_bind_and_draw_primitive` for a colour or a segmentation pass."""
            self._set(program, "M", pose)
            primitive._bind()
            if seg:
                GL.glEnable(GL.GL_CULL_FACE)
                GL.glEnable(GL.GL_BLEND)
                GL.glCullFace(GL.GL_BACK)
                GL.glBlendFunc(GL.GL_ONE, GL.GL_ZERO)
                GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)
            else:
                self._bind_material(primitive.material, program)
            GL.glDisable(GL.GL_PROGRAM_POINT_SIZE)
            if primitive.mode == pyrender.constants.GLTF.POINTS:
                GL.glEnable(GL.GL_PROGRAM_POINT_SIZE)
                GL.glPointSize(self.point_size)
            instances = 1 if primitive.poses is None else len(primitive.poses)
            if primitive.indices is not None:
                GL.glDrawElementsInstanced(primitive.mode, primitive.indices.size, GL.GL_UNSIGNED_INT,
                                           None, instances)
            else:
                GL.glDrawArraysInstanced(primitive.mode, 0, len(primitive.positions), instances)
            primitive._unbind()

        def _bind_material(self, material, program) -> None:
            """A colour pass's textures, material uniforms and GL state, as pyrender sets them."""
            for flag, attribute, uniform in textures:
                if material.tex_flags & flag:
                    self._bind_texture(getattr(material, attribute), f"material.{uniform}", program)
            self._set(program, "material.emissive_factor", material.emissiveFactor)
            if isinstance(material, pyrender.MetallicRoughnessMaterial):
                self._set(program, "material.base_color_factor", material.baseColorFactor)
                self._set(program, "material.metallic_factor", material.metallicFactor)
                self._set(program, "material.roughness_factor", material.roughnessFactor)
            elif isinstance(material, pyrender.SpecularGlossinessMaterial):
                self._set(program, "material.diffuse_factor", material.diffuseFactor)
                self._set(program, "material.specular_factor", material.specularFactor)
                self._set(program, "material.glossiness_factor", material.glossinessFactor)
            GL.glEnable(GL.GL_BLEND)
            if material.alphaMode == "BLEND":
                GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
            else:
                GL.glBlendFunc(GL.GL_ONE, GL.GL_ZERO)
            GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_LINE if material.wireframe else GL.GL_FILL)
            if material.doubleSided:
                GL.glDisable(GL.GL_CULL_FACE)
            else:
                GL.glEnable(GL.GL_CULL_FACE)
                GL.glCullFace(GL.GL_BACK)

    return LeanRenderer
