"""Errors measured on frames the renderer draws: every mode of :mod:`dermis.render` on the reference spheres.

The CPU models of :mod:`dermis.reference.models` evaluate a shading formula on an ideal view; this
module asks the renderer itself (:func:`dermis.render.render_scene`, on whatever OpenGL driver the
process has: Mesa llvmpipe without a GPU) for the same picture and measures it with the same
metrics against the same ground truth.

The frame
---------
:func:`sphere_scene` builds a :class:`dermis.render.scene.Scene` that makes the frame's linear
radiance equal, pixel for pixel, to the quantity the references hold (normalised scattered
irradiance for a light of unit irradiance, :mod:`dermis.reference.ground_truth`):

* one skin sphere of radius rho at the origin, albedo 1, tessellated finely enough
  (:data:`SPHERE_SEGMENTS` x :data:`SPHERE_RINGS`) that its silhouette lies within 2e-5 rho of
  the true circle and its interpolated normals within about 1e-4 of the true ones;
* one directional light of colour 1 and intensity 1 shining along -L, no shadow map: the
  renderer folds pi into its lights (a white Lambertian surface facing the light reflects the
  light's colour), so a Lambert frame is saturate(N . L);
* specular 0 and no pore bump, so the frame is the diffuse term alone;
* the camera of :func:`dermis.reference.view.matching_camera` (far away on +z, field of view
  fitted to the sphere), so pixel [j, i] of a square frame sees the normal of pixel [j, i] of
  :func:`dermis.reference.view.sphere_view` to within about 1e-4;
* every other render setting (SSS taps, kernel, widths, LUT sizes) at the scene's defaults: the
  frame is what a user gets.

Probe rows use the same sphere without lights and with an SH probe holding the directional
light's L2 projection times pi (the probe pass divides the probe's irradiance by pi, the light
convention above), compared with the diffusion answer under that probe.

Variants (:func:`frame_variants`): every mode of :data:`dermis.render.MODES` at the renderer's
defaults; the ``preintegrated`` mode again with each other LUT geometry of
:data:`dermis.render.pipeline.LUT_GEOMETRIES`; each probe mode other than ``"none"`` (in
``lambert`` mode, without lights). A mode added to the renderer appears here without changes.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from dermis.errors import DermisError

#: Longitude and latitude subdivisions of the rendered sphere (silhouette within
#: rho (1 - cos(pi / (2 rings))) = 1.9e-5 rho of the circle, well under a pixel at any size used).
SPHERE_SEGMENTS = 512
SPHERE_RINGS = 256

#: Smallest tile side of the frame sheets, pixels (smaller frames are enlarged by whole factors).
SHEET_TILE_MINIMUM = 96

#: Gain of the difference images: 4 |frame - truth| per channel (an error of 0.25 is white).
DIFFERENCE_GAIN = 4.0

#: Prefix of every frame row's model name (CPU models of dermis.reference have none).
FRAME_PREFIX = "frame:"


@dataclass(frozen=True)
class FrameVariant:
    """One way of rendering the reference sphere.

    Attributes
    ----------
    name : str
        Row name: ``frame:<mode>``, ``frame:<mode>:<lut geometry>`` or ``frame:probe:<probe>``.
    mode : str
        Renderer mode (:data:`dermis.render.MODES`).
    light : {"directional", "sh"}
        The light of the ground truth it is compared with.
    description : str
        One line for the report's tables.
    lut_geometry : str or None
        LUT geometry passed to the renderer, None for the renderer's default.
    probe : str
        Probe mode (:data:`dermis.render.PROBE_MODES`).
    """

    name: str
    mode: str
    light: str
    description: str
    lut_geometry: str | None = None
    probe: str = "none"


def frame_variants(modes: Iterable[str] | None = None) -> tuple[FrameVariant, ...]:
    """The rendered variants of the accuracy tables (see the module notes).

    Parameters
    ----------
    modes : iterable of str, optional
        Renderer modes; every mode of :data:`dermis.render.MODES` by default.

    Returns
    -------
    tuple of FrameVariant
        Directional-light variants first (in mode order, LUT variants after their mode), then the
        probe variants.
    """
    from dermis.render.pipeline import LUT_GEOMETRIES, MODES, PROBE_MODES, render_scene

    chosen = MODES if modes is None else tuple(modes)
    for mode in chosen:
        if mode not in MODES:
            raise DermisError(f"unknown mode {mode!r}; use one of {', '.join(MODES)}")
    default_geometry = inspect.signature(render_scene).parameters["lut_geometry"].default
    variants = []
    for mode in chosen:
        note = f", {default_geometry} LUT" if mode == "preintegrated" else ""
        variants.append(FrameVariant(f"{FRAME_PREFIX}{mode}", mode, "directional", f"rendered frame, {mode}{note}"))
        if mode == "preintegrated":
            variants.extend(
                FrameVariant(
                    f"{FRAME_PREFIX}{mode}:{geometry}",
                    mode,
                    "directional",
                    f"rendered frame, {mode}, {geometry} LUT",
                    lut_geometry=geometry,
                )
                for geometry in LUT_GEOMETRIES
                if geometry != default_geometry
            )
    variants.extend(
        FrameVariant(
            f"{FRAME_PREFIX}probe:{probe}",
            "lambert",
            "sh",
            f"rendered frame, probe {probe} (the light's L2 SH, no direct light)",
            probe=probe,
        )
        for probe in PROBE_MODES
        if probe != "none"
    )
    return tuple(variants)


def sphere_scene(radius_mm, light_dir=None, sh=None):
    """The reference sphere as a renderer scene (see the module notes).

    Parameters
    ----------
    radius_mm : float
        Sphere radius, mm, > 0.
    light_dir : array_like, shape (3,), optional
        Direction towards a directional light of unit irradiance (view axes of
        :mod:`dermis.reference.view`); no direct light when omitted.
    sh : array_like, shape (9, 3), optional
        Irradiance-normalised radiance SH of a probe (:func:`dermis.sh.sh_directional_light` of a
        unit light); stored times pi, the renderer's light convention. No probe when omitted.

    Returns
    -------
    dermis.render.scene.Scene
    """
    from dermis.reference.view import matching_camera, unit_light
    from dermis.render.scene import Camera, Light, Probe, RenderSettings, Scene, SceneObject
    from dermis.shaders.material import material_values

    camera = Camera(**matching_camera(radius_mm))
    lights = ()
    if light_dir is not None:
        towards = unit_light(light_dir)
        lights = (Light(type="directional", direction=tuple(float(v) for v in -towards), color=(1.0, 1.0, 1.0)),)
    probe = None
    if sh is not None:
        coefficients = np.asarray(sh, dtype=np.float64) * math.pi
        if coefficients.shape != (9, 3) or not np.all(np.isfinite(coefficients)):
            raise DermisError(f"probe SH must be 9 rows of 3 finite numbers, got shape {coefficients.shape}")
        probe = Probe(sh=tuple(tuple(float(v) for v in row) for row in coefficients))
    sphere = SceneObject(
        mesh="sphere",
        albedo=(1.0, 1.0, 1.0),
        kind="skin",
        shape={"radius": float(radius_mm), "segments": SPHERE_SEGMENTS, "rings": SPHERE_RINGS},
        # The frames measure shading against references normalised by A: white, whatever the profile.
        albedo_from_profile=False,
    )
    return Scene(
        name=f"reference sphere {float(radius_mm):g} mm",
        camera=camera,
        lights=lights,
        objects=(sphere,),
        material=material_values({"specular": 0.0, "bump_amplitude": 0.0}),
        probe=probe,
        settings=RenderSettings(background=(0.0, 0.0, 0.0)),
    )


def render_frame(variant: FrameVariant, radius_mm, light_dir, size: int, profile) -> tuple[np.ndarray, np.ndarray]:
    """Render the reference sphere with one variant.

    Parameters
    ----------
    variant : FrameVariant
    radius_mm : float
        Sphere radius, mm.
    light_dir : array_like, shape (3,)
        Direction towards the light; for ``"sh"`` variants, the light the probe projects.
    size : int
        Frame width and height, pixels.
    profile : Profile or str

    Returns
    -------
    linear : ndarray, shape (size, size, 3), float32
        The frame's linear radiance (row 0 at the top), i.e. normalised scattered irradiance.
    covered : ndarray, shape (size, size), bool
        Pixels where the sphere was drawn.
    """
    from dermis.reference.view import check_size
    from dermis.render.pipeline import render_scene

    size = check_size(size)
    if variant.light == "sh":
        from dermis.sh.lights import sh_directional_light

        scene = sphere_scene(radius_mm, sh=sh_directional_light(light_dir))
    else:
        scene = sphere_scene(radius_mm, light_dir=light_dir)
    options: dict[str, Any] = {} if variant.lut_geometry is None else {"lut_geometry": variant.lut_geometry}
    result = render_scene(
        scene, mode=variant.mode, probe=variant.probe, size=size, profile=profile, aovs=True, **options
    )
    return result.linear, result.aovs["albedo"][..., 3] > 0.5


@dataclass
class FrameTable:
    """Rows of the rendered-frame accuracy table and the pictures kept for the report.

    Attributes
    ----------
    rows : list of dict
        Keys of :data:`dermis.reference.ROW_KEYS`, ``model`` being the variant's name.
    kept : dict
        radius (mm) -> {"truth": image, variant name: frame} at the light angle asked to keep,
        directional variants only, each (size, size, 3) float32.
    uncovered : int
        Pixels of the reference disc that no frame covered (0 when the tessellation is fine enough).
    """

    rows: list
    kept: dict
    uncovered: int


def frame_error_table(
    profile,
    radii,
    light_angles_deg,
    size: int,
    variants: Iterable[FrameVariant] | None = None,
    albedo=(1.0, 1.0, 1.0),
    exposure: float = 1.0,
    keep_angle_deg: float | None = None,
    progress: Callable[[int, int], None] | None = None,
    transport: dict | None = None,
) -> FrameTable:
    """Render every variant on every sphere and light angle and measure it against the references.

    Parameters
    ----------
    profile : Profile or str
        Profile of the renderer and the ground truth.
    radii : sequence of float
        Sphere radii, mm, > 0.
    light_angles_deg : sequence of float
        Angles between the view direction and the light, degrees
        (:func:`dermis.reference.view.light_direction`).
    size : int
        Frame and reference image side, pixels.
    variants : iterable of FrameVariant, optional
        :func:`frame_variants` by default.
    albedo, exposure
        Display settings of the CIEDE2000 metric (:func:`dermis.reference.compare_images`), as
        for the CPU rows.
    keep_angle_deg : float, optional
        Keep the frames and truths of this light angle (one of ``light_angles_deg``) for pictures.
    progress : callable(done, total), optional
        Called after each frame.
    transport : dict, optional
        radius (mm) -> :class:`dermis.reference.random_walk_radiance.TransportReference`: each
        frame of that radius is also measured against transport (what a camera sees of the
        random walk), under the directional light or the same SH probe.

    Returns
    -------
    FrameTable
        Rows ordered by radius, light angle, variant, reference: ``"diffusion"`` (reference noise
        0), then ``"transport"`` where given (its RMS standard error over the sphere).
    """
    from dermis.profiles import profile as resolve_profile
    from dermis.reference.ground_truth import diffusion_image, diffusion_sh_image
    from dermis.reference.metrics import compare_images
    from dermis.reference.sphere_quadrature import sphere_band_factors, sphere_table
    from dermis.reference.tables import check_grid
    from dermis.reference.view import light_direction, sphere_view

    profile = resolve_profile(profile)
    radii, angles, size = check_grid(radii, light_angles_deg, size)
    variants = frame_variants() if variants is None else tuple(variants)
    if not variants:
        raise DermisError("give at least one frame variant")
    _, mask = sphere_view(size)
    needs_sh = any(variant.light == "sh" for variant in variants)
    total = len(radii) * len(angles) * len(variants)
    done = 0
    rows, kept, uncovered = [], {}, 0
    for radius in radii:
        table = sphere_table(profile, radius)
        band_factors = sphere_band_factors(profile, radius) if needs_sh else None
        for angle in angles:
            light = light_direction(angle)
            truth = {"directional": diffusion_image(profile, radius, light, size, table=table)}
            if needs_sh:
                truth["sh"] = diffusion_sh_image(profile, radius, light, size, band_factors)
            physics = {}
            if transport is not None and radius in transport:
                from dermis.sh.lights import sh_directional_light

                physics["directional"] = transport[radius].image(light, size)
                if needs_sh:
                    physics["sh"] = transport[radius].probe_image(sh_directional_light(light), size)
            keep = keep_angle_deg is not None and math.isclose(angle, float(keep_angle_deg))
            if keep:
                kept[radius] = {"truth": truth["directional"]}
            for variant in variants:
                frame, covered = render_frame(variant, radius, light, size, profile)
                uncovered += int(np.count_nonzero(mask & ~covered))
                metrics = compare_images(frame, truth[variant.light], mask, albedo=albedo, exposure=exposure)
                rows.append(
                    {
                        "model": variant.name,
                        "radius_mm": radius,
                        "light_angle_deg": angle,
                        "light": variant.light,
                        "reference": "diffusion",
                        **metrics,
                        "reference_noise": 0.0,
                    }
                )
                if variant.light in physics:
                    image, noise = physics[variant.light]
                    rows.append(
                        {
                            "model": variant.name,
                            "radius_mm": radius,
                            "light_angle_deg": angle,
                            "light": variant.light,
                            "reference": "transport",
                            **compare_images(frame, image, mask, albedo=albedo, exposure=exposure),
                            "reference_noise": float(np.sqrt(np.mean(np.asarray(noise, np.float64)[mask] ** 2))),
                        }
                    )
                if keep and variant.light == "directional":
                    kept[radius][variant.name] = frame
                done += 1
                if progress is not None:
                    progress(done, total)
    return FrameTable(rows, kept, uncovered)


def _enlarge(image: np.ndarray, factor: int) -> np.ndarray:
    return np.repeat(np.repeat(image, factor, axis=0), factor, axis=1) if factor > 1 else image


def frame_sheet(
    truth: np.ndarray, frames: dict, exposure: float = 1.0, truth_label: str = "ground truth"
) -> np.ndarray:
    """A labelled sheet: the ground truth and each frame on top, each frame's difference below.

    Parameters
    ----------
    truth : ndarray, shape (H, W, 3)
        Linear ground truth.
    frames : dict of str to ndarray (H, W, 3)
        Linear frames by label.
    exposure : float
        Exposure of :func:`dermis.reference.tone_map` for the pictures.
    truth_label : str
        Caption of the first tile.

    Returns
    -------
    ndarray, shape (rows, columns, 3), uint8
        sRGB. Top row: tone_map of truth and frames. Bottom row, under each frame:
        sRGB(clip(:data:`DIFFERENCE_GAIN` |frame - truth|)) per channel (black = no error).
    """
    from dermis.io.srgb import srgb_encode
    from dermis.reference.metrics import tone_map
    from dermis.render.compare import CONSTANT_CAPTION_HEIGHT, CONSTANT_SHEET_GREY, assemble_sheet

    if not frames:
        raise DermisError("a frame sheet needs at least one frame")
    factor = max(1, math.ceil(SHEET_TILE_MINIMUM / truth.shape[1]))

    def encoded(image):
        return _enlarge(np.round(np.asarray(image) * 255.0).astype(np.uint8), factor)

    top = [encoded(tone_map(truth, exposure))] + [encoded(tone_map(frame, exposure)) for frame in frames.values()]
    differences = [
        encoded(srgb_encode(np.clip(DIFFERENCE_GAIN * np.abs(np.asarray(frame, np.float64) - truth), 0.0, 1.0)))
        for frame in frames.values()
    ]
    blank = np.full_like(top[0], CONSTANT_SHEET_GREY)
    upper = assemble_sheet(top, [truth_label, *frames])
    lower = assemble_sheet([blank, *differences], ["", *(f"|difference| x {DIFFERENCE_GAIN:g}" for _ in frames)])
    gap = np.full((CONSTANT_CAPTION_HEIGHT // 4, upper.shape[1], 3), CONSTANT_SHEET_GREY, np.uint8)
    return np.concatenate([upper, gap, lower], axis=0)
