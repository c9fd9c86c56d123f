"""The deferred skin pipeline: a frame is the passes of :mod:`dermis.render.passes` run in order.

``shadow`` -> ``gbuffer`` -> ``lighting`` -> ``indirect`` -> ``sss`` -> ``composite``, each a
``run(renderer, frame)`` over one :class:`~dermis.render.frame.Frame` and timed with a
GL_TIME_ELAPSED query (``RenderResult.timings``). GL resources live in
:class:`~dermis.render.gpu.Renderer`; the numbers shaders and Python share in
:mod:`dermis.shaders.codes`; the baked tables in :mod:`dermis.render.tables`.

Modes: ``lambert``, ``ue4_preintegrated``, ``preintegrated``, ``preintegrated_normal_blur``
(the pre-integrated LUT for every light), ``ssss`` (Lambert light scattered by the separable pass
that follows the surface, Jimenez et al. 2015; ``sss_kernel = "jimenez2015"`` in a scene's
``[render]`` gives the reference kernel and its follow-surface lerp) and ``ssss_disk`` (one pass
of importance-sampled disk taps, Golubev 2018).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from dermis.errors import DermisError
from dermis.profiles import Profile
from dermis.profiles import profile as resolve_profile
from dermis.render.context import make_current
from dermis.render.frame import Frame, RenderOptions, timed
from dermis.render.gpu import GBUFFER_TARGETS, Renderer
from dermis.render.passes import PASSES
from dermis.render.passes.lighting import CONSTANT_SHADOW_BIAS, CONSTANT_TRANSLUCENCY_SHRINK, MODE_SURFACES
from dermis.render.passes.sss import (
    CONSTANT_DISK_MAX_SAMPLES,
    ScreenView,
    disk,
    separable_reference,
    separable_surface,
)
from dermis.render.scene import Scene, load_scene
from dermis.render.tables import (
    CONSTANT_CURVATURE_MAX,
    CONSTANT_LUT_HEIGHT,
    CONSTANT_LUT_WIDTH,
    CONSTANT_TRANSMITTANCE_TEXELS,
    transmittance_table,
)
from dermis.shaders.codes import MATERIAL_CLASSES, PROBE_MODES

__all__ = [
    "CONSTANT_CURVATURE_MAX",
    "CONSTANT_LUT_HEIGHT",
    "CONSTANT_LUT_WIDTH",
    "CONSTANT_MAX_SIZE",
    "CONSTANT_SHADOW_BIAS",
    "CONSTANT_TRANSLUCENCY_SHRINK",
    "CONSTANT_TRANSMITTANCE_TEXELS",
    "LUT_GEOMETRIES",
    "MODES",
    "MODE_SURFACES",
    "PROBE_MODES",
    "Renderer",
    "RenderResult",
    "blur_image",
    "disk_blur_image",
    "render",
    "render_scene",
    "shared_renderer",
    "surface_blur_image",
    "transmittance_table",
]

MODES = tuple(MODE_SURFACES)
#: Geometries of dermis.bake.preintegrated a pre-integrated mode can use (UE4's mode bakes "ue4"), and
#: dermis.reference.transport's random-walk LUT (render.tables.transport_lut).
LUT_GEOMETRIES = ("ring", "sphere", "penner-book", "transport")
#: Largest image side, pixels (nine float32 RGBA targets: 2.4 GB at 4096 x 4096).
CONSTANT_MAX_SIZE = 4096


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
        ((H, W, 3) float32, diffuse after the SSS pass), all with row 0 at the top.
    """

    linear: np.ndarray
    display: np.ndarray
    timings: dict
    aovs: dict = field(default_factory=dict)


def _read(texture, channels: int, dtype) -> np.ndarray:
    width, height = texture.size
    data = np.frombuffer(texture.read(), dtype=dtype).reshape(height, width, -1)
    return np.ascontiguousarray(data[::-1, :, :channels])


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


def render(
    renderer: Renderer,
    scene: Scene,
    mode: str,
    translucency: bool | None,
    probe: str | None,
    size,
    profile_: Profile,
    lut_geometry: str = "ring",
    aovs: bool = False,
) -> RenderResult:
    """Render one frame with a given renderer; see :func:`render_scene` for the parameters."""
    translucency = scene.settings.translucency if translucency is None else translucency
    probe = scene.settings.probe if probe is None else probe
    width, height = _check_options(mode, translucency, probe, size, lut_geometry)
    if probe != "none" and scene.probe is None:
        raise DermisError(f"scene {scene.name} has no [probe]; use --probe none or add a [probe] table")
    # GL calls go to whichever context is current on this thread (see render.context.gl_context).
    make_current(renderer.ctx)
    started = time.perf_counter()
    options = RenderOptions(mode, translucency, probe, lut_geometry, profile_)
    frame = Frame.start(renderer, scene, options, width, height)
    for name, stage in PASSES:
        with timed(renderer.ctx, frame.timings, name):
            stage.run(renderer, frame)

    targets = frame.targets
    linear = _read(targets["linear"], 3, np.float32)
    display = _read(targets["display"], 3, np.uint8)
    frame.timings["total_cpu_ms"] = (time.perf_counter() - started) * 1e3
    result = RenderResult(linear, display, frame.timings)
    if aovs:
        result.aovs = {name: _read(targets[name], 4, np.float32) for name in GBUFFER_TARGETS}
        result.aovs["diffuse"] = _read(frame.diffuse, 3, np.float32)
        result.aovs["specular"] = _read(targets["specular"], 3, np.float32)
    return result


# ---------------------------------------------------------------------- SSS passes on given images
def _screen_inputs(renderer: Renderer, image, depth, skin, normals=None):
    """Write given images into the renderer's targets as the SSS passes read them."""
    image = np.asarray(image, dtype=np.float32)
    height, width, _ = image.shape
    targets = renderer.targets(width, height)

    def upload(name, rgba):
        targets[name].write(np.ascontiguousarray(rgba[::-1], dtype=np.float32).tobytes())

    rgba = np.zeros((height, width, 4), np.float32)
    rgba[..., :3] = image
    upload("diffuse", rgba)
    position = np.zeros((height, width, 4), np.float32)
    position[..., 3] = depth
    upload("position", position)
    albedo = np.zeros((height, width, 4), np.float32)
    albedo[..., 3] = np.where(np.asarray(skin, bool), MATERIAL_CLASSES["skin"], MATERIAL_CLASSES["opaque"])
    upload("albedo", albedo)
    blurred = np.zeros((height, width, 4), np.float32)
    blurred[..., 2] = 1.0
    if normals is not None:
        blurred[..., :3] = normals
    upload("blurred", blurred)
    renderer.ctx.disable(renderer.ctx.BLEND)
    return targets, width, height


def _screen_view(width, height, fov_y) -> ScreenView:
    return ScreenView(width, height, float(np.tan(np.radians(fov_y) / 2.0)), np.eye(3))


def blur_image(
    renderer: Renderer, image, depth, skin, kernel, fov_y: float, sss_width: float = 1.0, follow_surface: float = 1.0
) -> np.ndarray:
    """Run Jimenez et al.'s separable pass (given kernel, follow-surface lerp) alone on given images.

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
    sss_width : float
        Scale of the offsets.
    follow_surface : float
        1/mm, the lerp's factor (0 = none).

    Returns
    -------
    ndarray, shape (H, W, 3), float32
    """
    make_current(renderer.ctx)
    targets, width, height = _screen_inputs(renderer, image, depth, skin)
    result = separable_reference(
        renderer, targets, _screen_view(width, height, fov_y), kernel, sss_width, follow_surface
    )
    return _read(result, 3, np.float32)


def surface_blur_image(
    renderer: Renderer, image, depth, skin, profile_, fov_y: float, taps: int = 17, sss_width: float = 1.0
) -> np.ndarray:
    """Run the surface-following separable pass (mode ``ssss``) alone on given images.

    Parameters as :func:`blur_image`; ``profile_`` is the profile (or its name) whose marginal
    weights the taps, ``taps`` their number (odd, 3 .. 25).
    """
    make_current(renderer.ctx)
    targets, width, height = _screen_inputs(renderer, image, depth, skin)
    view = _screen_view(width, height, fov_y)
    result = separable_surface(renderer, targets, view, resolve_profile(profile_), taps, sss_width)
    return _read(result, 3, np.float32)


def disk_blur_image(
    renderer: Renderer,
    image,
    depth,
    skin,
    normals,
    profile_,
    fov_y: float,
    sss_width: float = 1.0,
    max_samples: int = CONSTANT_DISK_MAX_SAMPLES,
) -> np.ndarray:
    """Run the disk pass (mode ``ssss_disk``) alone on given images.

    Parameters as :func:`blur_image`, and ``normals`` (H, W, 3), unit view-space normals (+z
    towards the camera), for the area factor.
    """
    make_current(renderer.ctx)
    targets, width, height = _screen_inputs(renderer, image, depth, skin, normals)
    view = _screen_view(width, height, fov_y)
    result = disk(renderer, targets, view, resolve_profile(profile_), sss_width, max_samples)
    return _read(result, 3, np.float32)


# ---------------------------------------------------------------------- entry point
_SHARED: dict = {}


def shared_renderer() -> Renderer:
    """The process's renderer on the shared headless context."""
    if "renderer" not in _SHARED:
        _SHARED["renderer"] = Renderer()
    return _SHARED["renderer"]


def render_scene(
    scene="sphere",
    mode: str = "preintegrated",
    translucency: bool | None = None,
    probe: str | None = None,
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
    translucency : bool, optional
        Add light transmitted through thin parts (shadow-casting lights only). Default: the
        scene's ``render.translucency``.
    probe : {"none", "lambert", "skin-zh"}, optional
        Diffuse from the scene's SH light probe: none, clamped-cosine irradiance, or the skin
        zonal harmonics transfer indexed by curvature. Default: the scene's ``render.probe``.
    size : int or (int, int)
        Image size in pixels, N or (width, height).
    profile : str, Path or Profile
        Diffusion profile (registered name or profile JSON file).
    lut_geometry : {"ring", "sphere", "penner-book", "transport"}
        Geometry the pre-integrated LUT is baked for (``ue4_preintegrated`` always uses ``"ue4"``);
        ``"transport"`` is the random-walk LUT (a first bake takes seconds, then it is cached).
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
