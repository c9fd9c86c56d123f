"""The deferred skin pipeline: shadow maps, G-buffer, lighting, separable SSS, composite.

Passes, in order (each timed with a GL_TIME_ELAPSED query, reported in ``RenderResult.timings``):

``shadow``
    Per shadow-casting light, a map of linear light distances (mm): orthographic for directional
    lights, perspective for spot lights, six faces in one texture for point lights
    (``shaders/common_shadow.glsl``).
``gbuffer``
    Albedo and material class, detail normal and curvature, position and linear depth, blurred
    normal (``shaders/gbuffer.frag``).
``lighting``
    One full-screen draw per light, added into a diffuse and a separate specular HDR target; the
    mode's ``surface_*.glsl`` file gives the diffuse term; translucency from the shadow map.
``indirect``
    Light probe diffuse (Lambert or skin zonal harmonics) and emitters' radiance.
``sss``
    ``ssss`` mode only: separable blur of the diffuse target, horizontal then vertical.
``composite``
    Diffuse + specular = the linear frame (EXR); exposure, ACES fitted tone map (Narkowicz 2015)
    and sRGB encoding = the display frame (PNG).

Modes: ``lambert``, ``ue4_preintegrated``, ``preintegrated``, ``preintegrated_normal_blur``
(the pre-integrated LUT for every light) and ``ssss`` (Lambert irradiance blurred by the
separable kernel of the profile, Jimenez et al. 2015).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dermis.errors import DermisError
from dermis.profiles import Profile
from dermis.profiles import profile as resolve_profile
from dermis.render.context import gl_context
from dermis.render.meshes import (
    Mesh,
    load_mesh_file,
    plane_mesh,
    slab_mesh,
    sphere_mesh,
)
from dermis.render.scene import Scene, load_scene
from dermis.render.shader_source import assemble
from dermis.render.transforms import (
    CUBE_FACES,
    gl_bytes,
    look_at,
    orthographic,
    perspective,
    translation,
)

#: Shading modes and the surface file each uses for skin_diffuse.
MODE_SURFACES = {
    "lambert": "surface_lambert.glsl",
    "ue4_preintegrated": "surface_ue4_preintegrated.glsl",
    "preintegrated": "surface_preintegrated.glsl",
    "preintegrated_normal_blur": "surface_preintegrated_normal_blur.glsl",
    "ssss": "surface_lambert.glsl",
}
MODES = tuple(MODE_SURFACES)
PROBE_MODES = ("none", "lambert", "skin-zh")
#: Geometries of dermis.bake.preintegrated a pre-integrated mode can use (UE4's mode bakes "ue4").
LUT_GEOMETRIES = ("ring", "sphere", "penner-book")

#: Largest image side, pixels (nine float32 RGBA targets: 2.4 GB at 4096 x 4096).
CONSTANT_MAX_SIZE = 4096
#: Pre-integrated LUT size (width = N.L samples, height = curvature samples) and range.
CONSTANT_LUT_WIDTH = 256
CONSTANT_LUT_HEIGHT = 128
#: Largest curvature of the LUT, 1/mm (a 2 mm radius; Penner's common mapping r = 2 mm / v).
CONSTANT_CURVATURE_MAX = 0.5
#: Texels of the transmittance table T(d) (quadratically spaced in d).
CONSTANT_TRANSMITTANCE_TEXELS = 512
#: Translucency position shrink along the normal, mm (Jimenez et al. 2010 use 0.005 scene units).
CONSTANT_TRANSLUCENCY_SHRINK = 0.005
#: Shadow-map comparison bias, mm.
CONSTANT_SHADOW_BIAS = 0.05
#: Value a shadow map holds where nothing was drawn: no occluder, fully lit.
CONSTANT_SHADOW_CLEAR = 1.0e30

_LIGHT_TYPE_CODE = {"directional": 0, "spot": 1, "point": 2}
_OBJECT_CLASS = {"skin": 1, "emitter": 2, "opaque": 3}
_GBUFFER = ("albedo", "normal", "position", "blurred")


@dataclass
class RenderResult:
    """A rendered frame.

    Attributes
    ----------
    linear : ndarray, shape (H, W, 3), float32
        Linear scene radiance before exposure and tone mapping (what the EXR holds); row 0 is the
        top of the image.
    display : ndarray, shape (H, W, 3), uint8
        Exposed, tone-mapped (ACES fitted), sRGB-encoded frame (what the PNG holds).
    timings : dict
        Pass name -> GPU milliseconds (GL_TIME_ELAPSED queries; NaN where the driver could not
        time a pass), plus ``"total_cpu_ms"`` (wall time of the whole call, read-back included).
        The first frame of a process includes the driver's shader compilation.
    aovs : dict
        Only with ``aovs=True``: ``"albedo"``, ``"normal"``, ``"position"``, ``"blurred"`` (the
        G-buffer, (H, W, 4) float32 each, see gbuffer.frag), ``"diffuse"`` and ``"specular"``
        ((H, W, 3) float32, diffuse after the SSS blur), all with row 0 at the top.
    """

    linear: np.ndarray
    display: np.ndarray
    timings: dict
    aovs: dict = field(default_factory=dict)


def _profile_key(profile_: Profile) -> str:
    return json.dumps(profile_.to_dict(), sort_keys=True)


def transmittance_table(profile_: Profile, texels: int = CONSTANT_TRANSMITTANCE_TEXELS) -> tuple[np.ndarray, float]:
    """T(d) sampled for the translucency lookup.

    Returns
    -------
    table : ndarray, shape (texels, 3), float32
        ``profile_.transmittance`` at d_i = d_max (i / (texels - 1))^2.
    d_max : float
        mm; the smallest of 1, 2, 4, ... 64 mm at which every channel is below 1e-5 of its T(0).
    """
    start = np.asarray(profile_.transmittance(np.array([0.0])))[0]
    d_max = 64.0
    for candidate in 2.0 ** np.arange(0, 7):
        if np.all(np.asarray(profile_.transmittance(np.array([candidate])))[0] <= 1e-5 * np.maximum(start, 1e-30)):
            d_max = float(candidate)
            break
    d = d_max * np.linspace(0.0, 1.0, texels) ** 2
    return np.asarray(profile_.transmittance(d), dtype=np.float32), d_max


def _build_meshes(item, folder) -> list[Mesh]:
    """The meshes of one scene object (built-in shape or file)."""
    shape = dict(item.shape)
    if item.mesh == "sphere":
        return [sphere_mesh(**shape)]
    if item.mesh == "plane":
        return [plane_mesh(shape.pop("width", 50.0), shape.pop("height", 50.0), **shape)]
    if item.mesh == "slab":
        thickness = shape.pop("thickness", 2.0)
        thickness = tuple(thickness) if isinstance(thickness, list) else thickness
        return [slab_mesh(shape.pop("width", 30.0), shape.pop("height", 30.0), thickness, **shape)]
    path = Path(item.mesh)
    if folder is not None and not path.is_absolute():
        path = Path(folder) / path
    return load_mesh_file(path, shape.get("scale"))


class Renderer:
    """Owns GL objects (programs, buffers, textures, targets) and renders scenes.

    One renderer per GL context; :func:`render_scene` uses a shared one. Programs, meshes and
    baked textures are cached, so repeated renders only pay for the draws.
    """

    def __init__(self, ctx=None):
        self.ctx = ctx or gl_context()
        self._programs: dict = {}
        self._meshes: dict = {}
        self._cache: dict = {}
        self._targets: dict = {}
        self._shadow_targets: dict = {}
        self._fullscreen_arrays: dict = {}
        self.blank_texture = self.ctx.texture((1, 1), 4, np.zeros(4, np.float32).tobytes(), dtype="f4")

    # ------------------------------------------------------------------ resources
    def program(self, vertex: str, fragment: str, defines: dict | None = None, slots: dict | None = None):
        """A compiled program from library files (cached by its sources)."""
        key = (vertex, fragment, json.dumps(defines or {}, sort_keys=True), json.dumps(slots or {}, sort_keys=True))
        if key not in self._programs:
            self._programs[key] = self.ctx.program(
                vertex_shader=assemble(vertex, "330", defines, slots),
                fragment_shader=assemble(fragment, "330", defines, slots),
            )
        return self._programs[key]

    def fullscreen(self, program) -> None:
        """Draw the full-screen triangle with ``program`` (no vertex buffer: fullscreen.vert)."""
        if program.glo not in self._fullscreen_arrays:
            self._fullscreen_arrays[program.glo] = self.ctx.vertex_array(program, [])
        self._fullscreen_arrays[program.glo].render(vertices=3)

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

            def float_target():
                texture = ctx.texture(size, 4, dtype="f4")
                texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
                texture.repeat_x = texture.repeat_y = False
                return texture

            t = {
                name: float_target() for name in (*_GBUFFER, "diffuse", "specular", "blur", "blurred_diffuse", "linear")
            }
            for name in _GBUFFER:
                t[name].filter = (moderngl.NEAREST, moderngl.NEAREST)
            t["display"] = ctx.texture(size, 4, dtype="f1")
            t["depth"] = ctx.depth_renderbuffer(size)
            t["fb_gbuffer"] = ctx.framebuffer([t[name] for name in _GBUFFER], t["depth"])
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
    def scene_meshes(self, scene: Scene) -> list:
        """(object, mesh buffers, model matrix, object index) for every drawable mesh of the scene.

        Meshes are built (or loaded) once per distinct description and kept on the GPU.
        """
        drawables = []
        for index, item in enumerate(scene.objects):
            key = (item.mesh, json.dumps(item.shape, sort_keys=True), str(scene.folder))
            if key not in self._meshes:
                self._meshes[key] = [self._upload(mesh) for mesh in _build_meshes(item, scene.folder)]
            for buffers in self._meshes[key]:
                drawables.append((item, buffers, translation(item.position), index))
        return drawables

    def _upload(self, mesh: Mesh):
        return (self.ctx.buffer(mesh.interleaved().tobytes()), self.ctx.buffer(mesh.indices.tobytes()), mesh)

    @staticmethod
    def scene_bounds(drawables) -> tuple[np.ndarray, float]:
        """(centre, radius) of a sphere around every drawable, mm."""
        lows, highs = [], []
        for item, (_, _, mesh), model, _ in drawables:
            low, high = mesh.bounds
            lows.append(low + model[:3, 3])
            highs.append(high + model[:3, 3])
        low, high = np.min(lows, axis=0), np.max(highs, axis=0)
        return 0.5 * (low + high), max(0.5 * float(np.linalg.norm(high - low)), 1e-3)

    # ------------------------------------------------------------------ passes
    def light_matrices(self, light, centre, radius) -> tuple[list, np.ndarray]:
        """(list of world->clip matrices, the 'u_light_position' vector) for a light's shadow map."""
        axis = np.asarray(light.direction)
        if light.type == "directional":
            origin = centre - axis * (radius * 1.5)
            view = look_at(origin, origin + axis, (0.0, 1.0, 0.0))
            return [orthographic(radius, radius, 0.0, radius * 3.0) @ view], origin
        position = np.asarray(light.position)
        far = float(np.linalg.norm(position - centre)) + radius * 1.5
        near = max(far * 1e-4, 0.01)
        if light.type == "spot":
            view = look_at(position, position + axis, (0.0, 1.0, 0.0))
            return [perspective(2.0 * light.cone[1], 1.0, near, far) @ view], position
        return [
            perspective(90.0, 1.0, near, far) @ look_at(position, position + np.asarray(d), up) for d, up in CUBE_FACES
        ], position

    def render_shadow(self, index, light, drawables, centre, radius, size):
        """Fill one light's shadow map.

        Returns (texture, matrices, light position, (1/width, 1/height), texel size), the texel
        size in mm (directional) or mm per mm of distance (spot, point), for the bias.
        """
        matrices, origin = self.light_matrices(light, centre, radius)
        faces = len(matrices)
        texture, framebuffer = self.shadow_target(index, size * faces, size)
        program = self.program("shadow.vert", "shadow.frag")
        framebuffer.use()
        framebuffer.clear(CONSTANT_SHADOW_CLEAR, 0.0, 0.0, 1.0, depth=1.0)
        self.set_light_uniforms(program, light, matrices, origin)
        for face, matrix in enumerate(matrices):
            framebuffer.viewport = (face * size, 0, size, size)
            program["u_light_view_projection"].write(gl_bytes(matrix))
            for item, (vbo, ibo, _), model, _ in drawables:
                if item.kind == "emitter":
                    continue
                program["u_model"].write(gl_bytes(model))
                self.draw_mesh(program, vbo, ibo, ("in_position",))
        if light.type == "directional":
            texel_size = 2.0 * radius / size
        elif light.type == "spot":
            texel_size = 2.0 * math.tan(math.radians(light.cone[1])) / size
        else:
            texel_size = 2.0 / size
        return texture, matrices, origin, (1.0 / (size * faces), 1.0 / size), texel_size

    def draw_mesh(self, program, vbo, ibo, attributes):
        """Draw an indexed mesh buffer with the given vertex attributes bound (others skipped)."""
        layout = {"in_position": "3f", "in_normal": "3f", "in_uv": "2f", "in_curvature": "1f"}
        names = ("in_position", "in_normal", "in_uv", "in_curvature")
        fmt = " ".join(layout[n] if n in attributes and n in program else layout[n].replace("f", "x4") for n in names)
        used = [n for n in names if n in attributes and n in program]
        vao = self.ctx.vertex_array(program, [(vbo, fmt, *used)], index_buffer=ibo, index_element_size=4)
        vao.render()
        vao.release()

    @staticmethod
    def set_light_uniforms(program, light, matrices, origin):
        """Light type, position, axis and shadow-map matrices (common_shadow.glsl)."""
        if "u_light_type" in program:
            program["u_light_type"].value = _LIGHT_TYPE_CODE[light.type]
        if "u_light_position" in program:
            program["u_light_position"].value = tuple(float(v) for v in origin)
        if "u_light_axis" in program:
            program["u_light_axis"].value = tuple(float(v) for v in light.direction)
        if "u_light_matrix" in program:
            padded = list(matrices) + [np.eye(4)] * (6 - len(matrices))
            program["u_light_matrix"].write(b"".join(gl_bytes(m) for m in padded))

    @staticmethod
    def set_uniform(program, name, value):
        """Set a uniform if the compiler kept it (unused uniforms are optimised away)."""
        if name in program:
            uniform = program[name]
            if isinstance(value, (bytes, bytearray)):
                uniform.write(value)
            else:
                uniform.value = value


_INVALID_QUERY_NS = 2**32 - 1


def _timed(ctx, timings: dict, name: str):
    """A GL_TIME_ELAPSED query whose result is added to ``timings[name]`` (ms) on exit."""

    class _Timer:
        def __enter__(self):
            self.query = ctx.query(time=True)
            self.query.__enter__()
            return self

        def __exit__(self, *exc):
            self.query.__exit__(*exc)
            elapsed = self.query.elapsed
            # Some drivers (llvmpipe, on a process's first draws) report 2^32 - 1 ns for a
            # query they could not time: keep that out of the numbers.
            value = float("nan") if elapsed >= _INVALID_QUERY_NS else elapsed / 1e6
            timings[name] = timings.get(name, 0.0) + value
            return False

    return _Timer()


def _frame_uniforms(renderer: Renderer, program, targets, camera_position):
    """Bind the G-buffer to texture units 0..3 and set the camera position."""
    for unit, name in enumerate(_GBUFFER):
        targets[name].use(location=unit)
        Renderer.set_uniform(program, f"u_gbuffer_{name}", unit)
    Renderer.set_uniform(program, "u_camera_position", tuple(float(v) for v in camera_position))


def _material_uniforms(program, material: dict):
    for name, value in material.items():
        Renderer.set_uniform(program, f"u_{name}", value[0] if len(value) == 1 else value)


def _check_options(mode, translucency, probe, size, lut_geometry="ring"):
    if lut_geometry not in LUT_GEOMETRIES:
        raise DermisError(f"unknown LUT geometry {lut_geometry!r}; use one of {', '.join(LUT_GEOMETRIES)}")
    if mode not in MODE_SURFACES:
        raise DermisError(f"unknown mode {mode!r}; use one of {', '.join(MODES)}")
    if probe not in PROBE_MODES:
        raise DermisError(f"unknown probe mode {probe!r}; use one of {', '.join(PROBE_MODES)}")
    if not isinstance(translucency, bool):
        raise DermisError("translucency must be True or False")
    if isinstance(size, int):
        size = (size, size)
    try:
        width, height = (int(v) for v in size)
    except (TypeError, ValueError):
        raise DermisError(f"size must be N or (width, height) in pixels, got {size!r}") from None
    if not (1 <= width <= CONSTANT_MAX_SIZE and 1 <= height <= CONSTANT_MAX_SIZE):
        raise DermisError(f"image size must be 1..{CONSTANT_MAX_SIZE} pixels per side, got {width} x {height}")
    return width, height


def _lut_texture(renderer: Renderer, profile_: Profile, mode: str, geometry: str):
    from dermis.bake.preintegrated import bake_preintegrated

    lut_geometry = "ue4" if mode == "ue4_preintegrated" else geometry

    def build():
        lut = bake_preintegrated(
            profile_, CONSTANT_LUT_WIDTH, CONSTANT_LUT_HEIGHT, geometry=lut_geometry, kappa_max=CONSTANT_CURVATURE_MAX
        )
        if lut_geometry == "ue4":
            # UE4 stores this LUT in an unsigned 8-bit texture: its negative part (curvature
            # darkening the lit side) is lost. Clamp likewise, before filtering.
            lut = np.maximum(lut, 0.0)
        return renderer.float_texture(lut)

    return renderer.cached(("lut", _profile_key(profile_), lut_geometry), build)


def _transmittance_texture(renderer: Renderer, profile_: Profile):
    """(texture, d_max in mm) of the profile's T(d) table."""

    def build():
        table, d_max = transmittance_table(profile_)
        return renderer.float_texture(table[None]), d_max

    return renderer.cached(("transmittance", _profile_key(profile_)), build)


def separable_kernel(profile_: Profile, taps: int, kind: str = "profile") -> np.ndarray:
    """The SSS kernel rows (taps, 4) the blur uses.

    ``"profile"``: :func:`dermis.bake.kernel.kernel_from_profile` of the render's profile (all of
    the light blurred by the profile). ``"jimenez2015"``: :func:`dermis.bake.kernel.bake_kernel`,
    the reference kernel with its default strength and falloff, whatever the profile.
    """
    from dermis.bake.kernel import bake_kernel, kernel_from_profile

    if kind == "jimenez2015":
        return bake_kernel(taps)
    return kernel_from_profile(profile_, taps)


def kernel_bytes(kernel) -> bytes:
    """(taps, 4) kernel rows padded to the shader's 25 vec4s."""
    kernel = np.asarray(kernel, dtype=np.float32)
    if kernel.ndim != 2 or kernel.shape[1] != 4 or not 1 <= kernel.shape[0] <= 25:
        raise DermisError(f"an SSS kernel has shape (taps <= 25, 4), got {kernel.shape}")
    padded = np.zeros((25, 4), np.float32)
    padded[: kernel.shape[0]] = kernel
    return padded.tobytes()


def sss_pass(
    renderer: Renderer, targets: dict, kernel: bytes, taps: int, fov_y: float, sss_width: float, follow_surface: float
):
    """Blur ``targets["diffuse"]`` horizontally then vertically; returns the blurred texture.

    Reads the skin mask (albedo.a) and linear depth (position.w) of the G-buffer in ``targets``.
    """
    blur = renderer.program("fullscreen.vert", "post_sss_separable.frag")
    width, height = targets["diffuse"].size
    targets["albedo"].use(location=1)
    targets["position"].use(location=2)
    blur["u_gbuffer_albedo"].value = 1
    blur["u_gbuffer_position"].value = 2
    blur["u_kernel"].write(kernel)
    blur["u_kernel_taps"].value = taps
    blur["u_tan_half_fovy"].value = math.tan(math.radians(fov_y) / 2.0)
    blur["u_aspect"].value = width / height
    blur["u_sss_width"].value = sss_width
    blur["u_follow_surface"].value = follow_surface
    for source, framebuffer, direction in (
        (targets["diffuse"], targets["fb_blur"], (1.0, 0.0)),
        (targets["blur"], targets["fb_blurred"], (0.0, 1.0)),
    ):
        framebuffer.use()
        framebuffer.viewport = (0, 0, width, height)
        source.use(location=0)
        blur["u_color"].value = 0
        blur["u_direction"].value = direction
        renderer.fullscreen(blur)
    return targets["blurred_diffuse"]


def blur_image(
    renderer: Renderer, image, depth, skin, kernel, fov_y: float, sss_width: float = 1.0, follow_surface: float = 1.0
) -> np.ndarray:
    """Run the separable SSS pass alone on given images (for tests and experiments).

    Parameters
    ----------
    image : array_like, shape (H, W, 3)
        Linear diffuse light, row 0 at the top.
    depth : array_like, shape (H, W)
        Linear view depth, mm.
    skin : array_like, shape (H, W), bool
        Where the blur applies.
    kernel : array_like, shape (taps, 4)
        Kernel rows (r, g, b weight, offset mm), centre first.
    fov_y : float
        Vertical field of view, degrees.

    Returns
    -------
    ndarray, shape (H, W, 3), float32
    """
    image = np.asarray(image, dtype=np.float32)
    height, width, _ = image.shape
    targets = renderer.targets(width, height)
    rgba = np.zeros((height, width, 4), np.float32)
    rgba[..., :3] = image
    targets["diffuse"].write(np.ascontiguousarray(rgba[::-1]).tobytes())
    position = np.zeros((height, width, 4), np.float32)
    position[..., 3] = depth
    targets["position"].write(np.ascontiguousarray(position[::-1]).tobytes())
    albedo = np.zeros((height, width, 4), np.float32)
    albedo[..., 3] = np.where(np.asarray(skin, bool), 1.0, 3.0)
    targets["albedo"].write(np.ascontiguousarray(albedo[::-1]).tobytes())
    renderer.ctx.disable(renderer.ctx.BLEND)
    kernel = np.asarray(kernel, dtype=np.float32)
    result = sss_pass(renderer, targets, kernel_bytes(kernel), kernel.shape[0], fov_y, sss_width, follow_surface)
    return _read(result, 3, np.float32)


def _read(texture, channels: int, dtype) -> np.ndarray:
    width, height = texture.size
    data = np.frombuffer(texture.read(), dtype=dtype).reshape(height, width, -1)
    return np.ascontiguousarray(data[::-1, :, :channels])


def render(
    renderer: Renderer,
    scene: Scene,
    mode: str,
    translucency: bool,
    probe: str,
    size,
    profile_: Profile,
    lut_geometry: str = "ring",
    aovs: bool = False,
) -> RenderResult:
    """Render one frame with a given renderer; see :func:`render_scene` for the parameters."""
    import moderngl

    width, height = _check_options(mode, translucency, probe, size, lut_geometry)
    if probe != "none" and scene.probe is None:
        raise DermisError(f"scene {scene.name} has no [probe]; use --probe none or add a [probe] table")
    ctx = renderer.ctx
    started = time.perf_counter()
    timings: dict = {}
    settings = scene.settings
    camera = scene.camera
    drawables = renderer.scene_meshes(scene)
    centre, radius = renderer.scene_bounds(drawables)
    targets = renderer.targets(width, height)

    view = look_at(camera.position, camera.target, camera.up)
    projection = perspective(camera.fov_y, width / height, camera.near, camera.far)
    forward = np.asarray(camera.target, float) - np.asarray(camera.position, float)
    forward /= np.linalg.norm(forward)

    ctx.disable(moderngl.BLEND | moderngl.CULL_FACE)
    ctx.enable(moderngl.DEPTH_TEST)

    shadows = {}
    with _timed(ctx, timings, "shadow"):
        for index, light in enumerate(scene.lights):
            if light.shadows:
                shadows[index] = renderer.render_shadow(
                    index, light, drawables, centre, radius, settings.shadow_map_size
                )

    gbuffer = renderer.program(
        "gbuffer.vert", "gbuffer.frag", {"CURVATURE_FROM_DERIVATIVES": int(settings.curvature == "derivatives")}
    )
    with _timed(ctx, timings, "gbuffer"):
        targets["fb_gbuffer"].use()
        targets["fb_gbuffer"].viewport = (0, 0, width, height)
        targets["fb_gbuffer"].clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        gbuffer["u_view_projection"].write(gl_bytes(projection @ view))
        Renderer.set_uniform(gbuffer, "u_camera_position", tuple(float(v) for v in camera.position))
        Renderer.set_uniform(gbuffer, "u_camera_forward", tuple(float(v) for v in forward))
        _material_uniforms(gbuffer, scene.material)
        for item, (vbo, ibo, mesh), model, index in drawables:
            gbuffer["u_model"].write(gl_bytes(model))
            gbuffer["u_normal_matrix"].write(gl_bytes(np.linalg.inv(model[:3, :3]).T))
            Renderer.set_uniform(gbuffer, "u_albedo", tuple(float(v) for v in item.albedo))
            Renderer.set_uniform(gbuffer, "u_material_class", _OBJECT_CLASS[item.kind])
            for unit, (flag, name, image) in enumerate(
                (
                    ("u_has_albedo_map", "u_albedo_map", mesh.albedo_map),
                    ("u_has_normal_map", "u_normal_map", mesh.normal_map),
                )
            ):
                if image is not None:
                    renderer.cached(("map", name, id(mesh)), lambda image=image: renderer.float_texture(image)).use(
                        location=unit
                    )
                else:
                    renderer.blank_texture.use(location=unit)
                Renderer.set_uniform(gbuffer, flag, int(image is not None))
                Renderer.set_uniform(gbuffer, name, unit)
            # Emitters are not skin: no pore bump on them.
            bump = 0.0 if item.kind == "emitter" else scene.material["bump_amplitude"][0]
            Renderer.set_uniform(gbuffer, "u_bump_amplitude", bump)
            renderer.draw_mesh(gbuffer, vbo, ibo, ("in_position", "in_normal", "in_uv", "in_curvature"))

    ctx.disable(moderngl.DEPTH_TEST)
    lighting = renderer.program(
        "fullscreen.vert", "lighting.frag", {"TRANSLUCENCY": int(translucency)}, {"SKIN_SURFACE": MODE_SURFACES[mode]}
    )
    with _timed(ctx, timings, "lighting"):
        targets["fb_lighting"].use()
        targets["fb_lighting"].viewport = (0, 0, width, height)
        targets["fb_lighting"].clear(0.0, 0.0, 0.0, 0.0)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        _frame_uniforms(renderer, lighting, targets, camera.position)
        _material_uniforms(lighting, scene.material)
        if mode in ("ue4_preintegrated", "preintegrated", "preintegrated_normal_blur"):
            _lut_texture(renderer, profile_, mode, lut_geometry).use(location=4)
            Renderer.set_uniform(lighting, "u_preintegrated_lut", 4)
            Renderer.set_uniform(lighting, "u_curvature_max", CONSTANT_CURVATURE_MAX)
        if translucency:
            table, d_max = _transmittance_texture(renderer, profile_)
            table.use(location=6)
            Renderer.set_uniform(lighting, "u_transmittance_lut", 6)
            Renderer.set_uniform(lighting, "u_transmittance_max", d_max)
            Renderer.set_uniform(lighting, "u_translucency_scale", settings.translucency_scale)
            Renderer.set_uniform(lighting, "u_translucency_shrink", CONSTANT_TRANSLUCENCY_SHRINK)
        for index, light in enumerate(scene.lights):
            radiance = tuple(float(c) * light.intensity for c in light.color)
            Renderer.set_uniform(lighting, "u_light_radiance", radiance)
            cosines = (math.cos(math.radians(light.cone[1])), math.cos(math.radians(light.cone[0])))
            Renderer.set_uniform(lighting, "u_spot_cos", cosines)
            Renderer.set_uniform(lighting, "u_shadow_bias", CONSTANT_SHADOW_BIAS)
            if index in shadows:
                texture, matrices, origin, texel, texel_size = shadows[index]
                texture.use(location=5)
                Renderer.set_uniform(lighting, "u_shadow_texel", texel)
                Renderer.set_uniform(lighting, "u_shadow_texel_size", texel_size)
            else:
                matrices, origin = [np.eye(4)], np.asarray(light.position)
                renderer.blank_texture.use(location=5)
            Renderer.set_uniform(lighting, "u_shadow_map", 5)
            Renderer.set_uniform(lighting, "u_casts_shadow", int(index in shadows))
            Renderer.set_light_uniforms(lighting, light, matrices, origin)
            renderer.fullscreen(lighting)

    indirect = renderer.program(
        "fullscreen.vert",
        "lighting_indirect.frag",
        {"PROBE_MODE": PROBE_MODES.index(probe)},
        {"PROBE_SH": "common_sh.glsl" if probe != "none" else ""},
    )
    with _timed(ctx, timings, "indirect"):
        _frame_uniforms(renderer, indirect, targets, camera.position)
        if probe != "none":
            _probe_uniforms(renderer, indirect, scene, probe, profile_)
        renderer.fullscreen(indirect)
    ctx.disable(moderngl.BLEND)

    diffuse = targets["diffuse"]
    if mode == "ssss":
        with _timed(ctx, timings, "sss"):
            diffuse = sss_pass(
                renderer,
                targets,
                kernel_bytes(separable_kernel(profile_, settings.sss_taps, settings.sss_kernel)),
                settings.sss_taps,
                camera.fov_y,
                settings.sss_width,
                settings.follow_surface,
            )

    composite = renderer.program("fullscreen.vert", "post_composite.frag")
    with _timed(ctx, timings, "composite"):
        targets["fb_composite"].use()
        targets["fb_composite"].viewport = (0, 0, width, height)
        diffuse.use(location=0)
        targets["specular"].use(location=1)
        targets["albedo"].use(location=2)
        composite["u_diffuse"].value = 0
        composite["u_specular"].value = 1
        composite["u_gbuffer_albedo"].value = 2
        composite["u_background"].value = tuple(float(v) for v in settings.background)
        composite["u_exposure"].value = 2.0**settings.exposure
        renderer.fullscreen(composite)

    linear = _read(targets["linear"], 3, np.float32)
    display = _read(targets["display"], 3, np.uint8)
    timings["total_cpu_ms"] = (time.perf_counter() - started) * 1e3
    result = RenderResult(linear, display, timings)
    if aovs:
        result.aovs = {name: _read(targets[name], 4, np.float32) for name in _GBUFFER}
        result.aovs["diffuse"] = _read(diffuse, 3, np.float32)
        result.aovs["specular"] = _read(targets["specular"], 3, np.float32)
    return result


def _probe_uniforms(renderer: Renderer, program, scene: Scene, probe: str, profile_: Profile):
    """Upload the probe's SH coefficients (and the skin ZH table) for lighting_indirect.frag."""
    from dermis.render.probe import probe_uniforms

    probe_uniforms(renderer, program, scene, probe, profile_, CONSTANT_CURVATURE_MAX)


_SHARED: dict = {}


def shared_renderer() -> Renderer:
    """The process's renderer on the shared headless context."""
    if "renderer" not in _SHARED:
        _SHARED["renderer"] = Renderer()
    return _SHARED["renderer"]


def render_scene(
    scene="sphere",
    mode: str = "preintegrated",
    translucency: bool = False,
    probe: str = "none",
    size=256,
    profile="dEon2007",
    lut_geometry: str = "ring",
    aovs: bool = False,
) -> RenderResult:
    """Render a scene headless.

    Parameters
    ----------
    scene : str, Path or Scene
        Built-in name (``"sphere"``, ``"ear"``, ``"probe-sphere"``), a TOML scene file, a
        ``.gltf``/``.glb``/``.obj`` mesh, or a :class:`~dermis.render.scene.Scene`.
    mode : str
        One of :data:`MODES`.
    translucency : bool
        Add light transmitted through thin parts (shadow-casting lights only).
    probe : {"none", "lambert", "skin-zh"}
        Diffuse from the scene's SH light probe: none, clamped-cosine irradiance, or the skin
        zonal harmonics transfer indexed by curvature.
    size : int or (int, int)
        Image size in pixels, N or (width, height).
    profile : str, Path or Profile
        Diffusion profile (registered name or profile JSON file).
    lut_geometry : {"ring", "sphere", "penner-book"}
        Geometry the pre-integrated LUT is baked for (``ue4_preintegrated`` always uses ``"ue4"``).
    aovs : bool
        Also return the G-buffer and the diffuse/specular targets.

    Returns
    -------
    RenderResult

    Raises
    ------
    DermisError
        Unknown scene, mode, probe or profile; bad size; no GL context.
    """
    return render(
        shared_renderer(),
        load_scene(scene),
        mode,
        translucency,
        probe,
        size,
        resolve_profile(profile),
        lut_geometry,
        aovs,
    )
