"""Screen-space subsurface scattering of the diffuse light (modes ``ssss`` and ``ssss_disk``).

``ssss``, ``sss_kernel = "profile"`` (default)
    The separable pass whose weights follow the surface: 3-D distances from depth, the length of
    surface each tap stands for, the profile's 1-D marginal (``shaders/post_sss_separable.frag``
    with SSSS_SURFACE_WEIGHTS 1).
``ssss``, ``sss_kernel = "jimenez2015"``
    Jimenez et al.'s reference: SeparableSSS.h's kernel (:func:`dermis.bake.kernel.bake_kernel`,
    11, 17 or 25 taps) with its follow-surface lerp, whose strength is the reference's
    300 dpw sssWidth carried into mm: :func:`jimenez_follow_surface` times the scene's
    ``follow_surface`` (1 = the reference's own value).
``ssss_disk``
    One pass of importance-sampled disk taps with 3-D distance weights, after Golubev (2018)
    (``shaders/post_sss_disk.frag``).

Every variant reads only the G-buffer's material class and linear depth (and, for the disk, the
interpolated normal), so each can run alone on given images (:mod:`dermis.render.pipeline`'s
``blur_image``, ``surface_blur_image``, ``disk_blur_image``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dermis.errors import DermisError
from dermis.render.tables import sss_textures
from dermis.shaders.codes import TEXTURE_UNITS

#: Most disk taps per pixel, a multiple of the shader's groups of four (Golubev 2018's budgets are 20 / 40 / 80).
CONSTANT_DISK_MAX_SAMPLES = 64

#: SeparableSSS.h's follow-surface factor is 300 dpw sssWidth per unit of depth difference, in the
#: demo's units: its sssWidth = 0.012 units stands for 1.5 mm of kernel offset (dermis.bake.kernel's
#: unit notes), so one unit is 125 mm, and 300 x (1.5 mm / 125 mm) / 125 mm = 0.0288 per mm, per
#: unit of dpw = 1 / tan(fovy / 2) and of sss_width (Jimenez et al. 2012, SSSSBlurPS).
CONSTANT_JIMENEZ_FOLLOW_SURFACE_PER_MM = 300.0 * (1.5 / 125.0) / 125.0

_SSSS_MAX_TAPS = 25


@dataclass(frozen=True)
class ScreenView:
    """What the screen-space passes know of the camera.

    Attributes
    ----------
    width, height : int
        Pixels.
    tan_half_fov_y : float
    view_rotation : ndarray, shape (3, 3)
        World -> view rotation (normals of the G-buffer are in world space).
    """

    width: int
    height: int
    tan_half_fov_y: float
    view_rotation: np.ndarray

    @property
    def aspect(self) -> float:
        return self.width / self.height


def jimenez_follow_surface(fov_y: float, sss_width: float = 1.0) -> float:
    """SeparableSSS.h's follow-surface strength in 1/mm for a camera (see the constant's notes)."""
    return CONSTANT_JIMENEZ_FOLLOW_SURFACE_PER_MM * sss_width / math.tan(math.radians(fov_y) / 2.0)


def kernel_bytes(kernel) -> bytes:
    """(taps, 4) kernel rows padded to the shader's 25 vec4s."""
    kernel = np.asarray(kernel, dtype=np.float32)
    if kernel.ndim != 2 or kernel.shape[1] != 4 or not 1 <= kernel.shape[0] <= _SSSS_MAX_TAPS:
        raise DermisError(f"an SSS kernel has shape (taps <= {_SSSS_MAX_TAPS}, 4), got {kernel.shape}")
    padded = np.zeros((_SSSS_MAX_TAPS, 4), np.float32)
    padded[: kernel.shape[0]] = kernel
    return padded.tobytes()


def surface_offsets(radius_mm: float, taps: int) -> np.ndarray:
    """Kernel rows (taps, 4) carrying only the tap offsets (mm) of the surface-following pass:
    :func:`dermis.bake.kernel.kernel_offsets` scaled so that the outermost taps sit at ``radius_mm``."""
    from dermis.bake.kernel import _centre_first, kernel_offsets, kernel_range

    offsets = kernel_offsets(taps) * (radius_mm / kernel_range(taps))
    rows = np.zeros((taps, 4), np.float32)
    rows[:, 3] = _centre_first(offsets)
    return rows


def _bind_screen(program, targets, view: ScreenView, names=("albedo", "position")) -> None:
    for name in names:
        unit = TEXTURE_UNITS[f"gbuffer_{name}"]
        targets[name].use(location=unit)
        program.set(f"u_gbuffer_{name}", unit)
    program.set("u_tan_half_fovy", view.tan_half_fov_y)
    program.set("u_aspect", view.aspect)


def _two_passes(renderer, program, targets, view: ScreenView):
    """Run ``program`` horizontally (diffuse -> blur) then vertically (blur -> blurred_diffuse)."""
    unit = TEXTURE_UNITS["color"]
    for source, framebuffer, direction in (
        (targets["diffuse"], targets["fb_blur"], (1.0, 0.0)),
        (targets["blur"], targets["fb_blurred"], (0.0, 1.0)),
    ):
        framebuffer.use()
        framebuffer.viewport = (0, 0, view.width, view.height)
        source.use(location=unit)
        program.set("u_color", unit)
        program.set("u_direction", direction)
        renderer.fullscreen(program)
    return targets["blurred_diffuse"]


def separable_reference(renderer, targets, view: ScreenView, kernel, sss_width: float, follow_surface: float):
    """Jimenez et al.'s pass (kernel weights, follow-surface lerp with ``follow_surface`` in 1/mm)
    on ``targets["diffuse"]``; returns the blurred texture."""
    kernel = np.asarray(kernel, dtype=np.float32)
    program = renderer.program("fullscreen.vert", "post_sss_separable.frag", {"SSSS_SURFACE_WEIGHTS": 0})
    _bind_screen(program, targets, view)
    program.set("u_kernel", kernel_bytes(kernel))
    program.set("u_kernel_taps", int(kernel.shape[0]))
    program.set("u_sss_width", float(sss_width))
    program.set("u_follow_surface", float(follow_surface))
    return _two_passes(renderer, program, targets, view)


def separable_surface(renderer, targets, view: ScreenView, profile_, taps: int, sss_width: float):
    """The surface-following separable pass with ``profile_``'s marginal; returns the blurred texture."""
    tables, _, line_cdf, _, _ = sss_textures(renderer, profile_)
    program = renderer.program("fullscreen.vert", "post_sss_separable.frag", {"SSSS_SURFACE_WEIGHTS": 1})
    _bind_screen(program, targets, view)
    unit = TEXTURE_UNITS["profile_table"]
    line_cdf.use(location=unit)
    program.set("u_line_cdf", unit)
    program.set("u_radius_max", tables.radius_max * sss_width)
    program.set("u_kernel", kernel_bytes(surface_offsets(tables.radius_max, taps)))
    program.set("u_kernel_taps", int(taps))
    program.set("u_sss_width", float(sss_width))
    return _two_passes(renderer, program, targets, view)


def disk(renderer, targets, view: ScreenView, profile_, sss_width: float, max_samples: int = CONSTANT_DISK_MAX_SAMPLES):
    """The one-pass disk SSS of ``targets["diffuse"]`` into ``targets["blurred_diffuse"]``.

    ``max_samples`` is the most taps per pixel, used in groups of four (rounded down to a
    multiple of four, at least one group); fewer where the profile covers fewer pixels.
    """
    tables, profile_table, _, inverse_cdf, area_cdf = sss_textures(renderer, profile_)
    program = renderer.program("fullscreen.vert", "post_sss_disk.frag")
    _bind_screen(program, targets, view, ("albedo", "position", "blurred"))
    for name, texture in (
        ("color", targets["diffuse"]),
        ("profile_table", profile_table),
        ("inverse_cdf", inverse_cdf),
        ("disk_cdf", area_cdf),
    ):
        texture.use(location=TEXTURE_UNITS[name])
        program.set(f"u_{name}", TEXTURE_UNITS[name])
    program.set("u_view_rotation", np.ascontiguousarray(view.view_rotation.T, dtype=np.float32).tobytes())
    program.set("u_radius_max", tables.radius_max * sss_width)
    program.set("u_footprint_radius", tables.footprint_radius * sss_width)
    program.set("u_mixture_total", tables.mixture_total)
    program.set("u_mixture_weights", tuple(float(b) for b in tables.mixture_weights))
    program.set("u_sss_width", float(sss_width))
    program.set("u_max_samples", int(max_samples))
    framebuffer = targets["fb_blurred"]
    framebuffer.use()
    framebuffer.viewport = (0, 0, view.width, view.height)
    renderer.fullscreen(program)
    return targets["blurred_diffuse"]


def run(renderer, frame) -> None:
    """Scatter ``frame.diffuse`` in the screen-space SSS modes; other modes pass it through."""
    mode = frame.options.mode
    if mode not in ("ssss", "ssss_disk"):
        return
    settings, camera = frame.scene.settings, frame.camera
    view = ScreenView(frame.width, frame.height, camera.tan_half_fov_y, camera.view[:3, :3])
    profile_ = frame.options.profile
    if mode == "ssss_disk":
        frame.diffuse = disk(renderer, frame.targets, view, profile_, settings.sss_width)
    elif settings.sss_kernel == "jimenez2015":
        from dermis.bake.kernel import bake_kernel

        follow = settings.follow_surface * jimenez_follow_surface(camera.fov_y, settings.sss_width)
        frame.diffuse = separable_reference(
            renderer, frame.targets, view, bake_kernel(settings.sss_taps), settings.sss_width, follow
        )
    else:
        frame.diffuse = separable_surface(
            renderer, frame.targets, view, profile_, settings.sss_taps, settings.sss_width
        )
