"""GL resources of the renderer: programs that check their uniforms, targets, meshes, textures.

:class:`Renderer` owns every GL object of one context (programs, mesh buffers, baked textures,
render targets) and caches them, so repeated frames only pay for the draws. :class:`Program`
wraps a moderngl program with the names its source declares: setting a uniform the source does
not declare is an error (a typo never silently does nothing), while a declared uniform that the
compiler optimised away is skipped.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from dermis.render.meshes import Mesh, load_mesh_file, plane_mesh, slab_mesh, sphere_mesh
from dermis.render.transforms import translation
from dermis.shaders.source import assemble

#: G-buffer targets, in attachment order (see gbuffer.frag).
GBUFFER_TARGETS = ("albedo", "normal", "position", "blurred")

#: Full-screen float targets besides the G-buffer.
FRAME_TARGETS = ("diffuse", "specular", "blur", "blurred_diffuse", "linear")

_UNIFORM = re.compile(
    r"^[ \t]*uniform[ \t]+(?:(?:lowp|mediump|highp)[ \t]+)?\w+[ \t]+(\w+)[ \t]*(?:\[[^\]]*\])?[ \t]*;", re.MULTILINE
)


def declared_uniforms(source: str) -> frozenset[str]:
    """Names of the uniforms a GLSL source declares (arrays by their name without brackets)."""
    return frozenset(_UNIFORM.findall(source))


class Program:
    """A linked program and the uniforms its source declares.

    Attributes
    ----------
    gl : moderngl.Program
    declared : frozenset of str
    """

    def __init__(self, gl, sources):
        self.gl = gl
        self.declared = frozenset().union(*(declared_uniforms(source) for source in sources))

    @property
    def glo(self) -> int:
        return self.gl.glo

    def __contains__(self, name: str) -> bool:
        """Whether the linked program kept ``name`` (a uniform or a vertex attribute)."""
        return name in self.gl

    def set(self, name: str, value) -> None:
        """Set a uniform: a number, a tuple, or bytes (matrices, arrays).

        Raises
        ------
        KeyError
            If the program's source declares no uniform ``name``.
        """
        if name not in self.declared:
            raise KeyError(f"uniform {name!r} is not declared by this program; declared: {sorted(self.declared)}")
        if name not in self.gl:
            return
        uniform = self.gl[name]
        if isinstance(value, (bytes, bytearray)):
            uniform.write(value)
        else:
            uniform.value = value

    def update(self, values: dict) -> None:
        """:meth:`set` for every (name, value) of ``values``."""
        for name, value in values.items():
            self.set(name, value)


def build_meshes(item, folder) -> list[Mesh]:
    """The meshes of one scene object (built-in shape or file)."""
    shape = dict(item.shape)
    if item.mesh == "sphere":
        return [sphere_mesh(**shape)]
    if item.mesh == "plane":
        return [plane_mesh(shape.pop("width", 50.0), shape.pop("height", 50.0), **shape)]
    if item.mesh == "face":
        from dermis.render.face import face_mesh

        return [face_mesh()]
    if item.mesh == "head":
        from dermis.render.head import head_mesh

        return [head_mesh()]
    if item.mesh == "slab":
        thickness = shape.pop("thickness", 2.0)
        thickness = tuple(thickness) if isinstance(thickness, list) else thickness
        return [slab_mesh(shape.pop("width", 30.0), shape.pop("height", 30.0), thickness, **shape)]
    path = Path(item.mesh)
    if folder is not None and not path.is_absolute():
        path = Path(folder) / path
    return load_mesh_file(path, shape.get("scale"))


class Renderer:
    """Owns GL objects (programs, buffers, textures, targets) of one context.

    One renderer per GL context; :func:`dermis.render.pipeline.render_scene` uses a shared one.
    Programs, meshes and baked textures are cached.
    """

    def __init__(self, ctx=None):
        from dermis.render.context import gl_context

        self.ctx = ctx or gl_context()
        self._programs: dict = {}
        self._meshes: dict = {}
        self._cache: dict = {}
        self._targets: dict = {}
        self._shadow_targets: dict = {}
        self._fullscreen_arrays: dict = {}
        self.blank_texture = self.ctx.texture((1, 1), 4, np.zeros(4, np.float32).tobytes(), dtype="f4")

    # ------------------------------------------------------------------ programs
    def program(self, vertex: str, fragment: str, defines: dict | None = None, slots: dict | None = None) -> Program:
        """A compiled :class:`Program` from library files (cached by its sources)."""
        key = (vertex, fragment, json.dumps(defines or {}, sort_keys=True), json.dumps(slots or {}, sort_keys=True))
        if key not in self._programs:
            sources = (assemble(vertex, "330", defines, slots), assemble(fragment, "330", defines, slots))
            gl = self.ctx.program(vertex_shader=sources[0], fragment_shader=sources[1])
            self._programs[key] = Program(gl, sources)
        return self._programs[key]

    def fullscreen(self, program: Program) -> None:
        """Draw the full-screen triangle with ``program`` (no vertex buffer: fullscreen.vert)."""
        if program.glo not in self._fullscreen_arrays:
            self._fullscreen_arrays[program.glo] = self.ctx.vertex_array(program.gl, [])
        self._fullscreen_arrays[program.glo].render(vertices=3)

    def draw_mesh(self, program: Program, vbo, ibo, attributes) -> None:
        """Draw an indexed mesh buffer with the given vertex attributes bound (others skipped)."""
        layout = {"in_position": "3f", "in_normal": "3f", "in_uv": "2f", "in_curvature": "1f"}
        names = ("in_position", "in_normal", "in_uv", "in_curvature")
        fmt = " ".join(layout[n] if n in attributes and n in program else layout[n].replace("f", "x4") for n in names)
        used = [n for n in names if n in attributes and n in program]
        vao = self.ctx.vertex_array(program.gl, [(vbo, fmt, *used)], index_buffer=ibo, index_element_size=4)
        vao.render()
        vao.release()

    # ------------------------------------------------------------------ textures
    def cached(self, key, factory):
        """``factory()`` the first time ``key`` is asked for, the same object afterwards."""
        if key not in self._cache:
            self._cache[key] = factory()
        return self._cache[key]

    def float_texture(self, array: np.ndarray, linear: bool = True):
        """A float32 texture from an (H, W, C) array with row 0 at v = 0, clamped to edge."""
        import moderngl

        array = np.ascontiguousarray(array, dtype=np.float32)
        if array.ndim == 2:
            array = array[None]
        height, width, channels = array.shape
        texture = self.ctx.texture((width, height), channels, array.tobytes(), dtype="f4")
        texture.repeat_x = texture.repeat_y = False
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR) if linear else (moderngl.NEAREST, moderngl.NEAREST)
        return texture

    def targets(self, width: int, height: int) -> dict:
        """The frame's render targets at this size (only the latest size is kept)."""
        key = (width, height)
        if key not in self._targets:
            import moderngl

            for old in self._targets.values():
                for resource in old.values():
                    resource.release()
            self._targets.clear()

            ctx = self.ctx
            size = (width, height)

            def float_target(filtering):
                texture = ctx.texture(size, 4, dtype="f4")
                texture.filter = (filtering, filtering)
                texture.repeat_x = texture.repeat_y = False
                return texture

            t = {name: float_target(moderngl.NEAREST) for name in GBUFFER_TARGETS}
            t.update({name: float_target(moderngl.LINEAR) for name in FRAME_TARGETS})
            t["display"] = ctx.texture(size, 4, dtype="f1")
            t["depth"] = ctx.depth_renderbuffer(size)
            t["fb_gbuffer"] = ctx.framebuffer([t[name] for name in GBUFFER_TARGETS], t["depth"])
            t["fb_lighting"] = ctx.framebuffer([t["diffuse"], t["specular"]])
            t["fb_blur"] = ctx.framebuffer([t["blur"]])
            t["fb_blurred"] = ctx.framebuffer([t["blurred_diffuse"]])
            t["fb_composite"] = ctx.framebuffer([t["linear"], t["display"]])
            self._targets[key] = t
        return self._targets[key]

    def shadow_target(self, index: int, width: int, height: int):
        """(texture, framebuffer) of a shadow map of this size, one per light index."""
        key = (index, width, height)
        if key not in self._shadow_targets:
            import moderngl

            texture = self.ctx.texture((width, height), 1, dtype="f4")
            texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            texture.repeat_x = texture.repeat_y = False
            depth = self.ctx.depth_renderbuffer((width, height))
            self._shadow_targets[key] = (texture, self.ctx.framebuffer([texture], depth))
        return self._shadow_targets[key]

    # ------------------------------------------------------------------ scene geometry
    def scene_meshes(self, scene) -> list:
        """(object, mesh buffers, model matrix, object index) for every drawable mesh of the scene.

        Meshes are built (or loaded) once per distinct description and kept on the GPU.
        """
        drawables = []
        for index, item in enumerate(scene.objects):
            key = (item.mesh, json.dumps(item.shape, sort_keys=True), str(scene.folder))
            if key not in self._meshes:
                self._meshes[key] = [self._upload(mesh) for mesh in build_meshes(item, scene.folder)]
            for buffers in self._meshes[key]:
                drawables.append((item, buffers, translation(item.position), index))
        return drawables

    def _upload(self, mesh: Mesh):
        return (self.ctx.buffer(mesh.interleaved().tobytes()), self.ctx.buffer(mesh.indices.tobytes()), mesh)

    @staticmethod
    def scene_bounds(drawables) -> tuple[np.ndarray, float]:
        """(centre, radius) of a sphere around every drawable, mm."""
        lows, highs = [], []
        for _, (_, _, mesh), model, _ in drawables:
            low, high = mesh.bounds
            lows.append(low + model[:3, 3])
            highs.append(high + model[:3, 3])
        low, high = np.min(lows, axis=0), np.max(highs, axis=0)
        return 0.5 * (low + high), max(0.5 * float(np.linalg.norm(high - low)), 1e-3)
