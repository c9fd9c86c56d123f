"""How far a rendered sphere frame is from the exact answer for that sphere.

The built-in ``sphere`` scene is one skin sphere under one directional light. For a pixel that
sees the sphere at the point with outward normal N, the exact diffuse radiance of the diffusion
model is ``albedo x light x D(N . L)``, with D the sphere's normalised surface integral of the
profile (:func:`dermis.reference.sphere_quadrature.sphere_table`, the function the reference
images of :mod:`dermis.reference.ground_truth` tabulate) and L the unit vector towards the light.
:func:`sphere_frame_errors` renders a mode with specular off (``specular = 0``) and compares its
linear frame with that, pixel by pixel, over the skin pixels; N comes from the G-buffer's world
position (the direction from the sphere's centre), so the tessellation does not count as error.

Measures
--------
``rmse``
    Root mean square over skin pixels and RGB channels of (frame - exact), linear radiance.
``red_ratio``
    mean(R) / mean(G) of the frame over the pixels where Lambert's luminance (Rec. 709 Y) lies
    between 2 % and 20 % of its maximum: the band just before the terminator, where scattered
    light turns the shading red.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dermis.errors import DermisError

#: Lambert luminance band (fractions of the frame's maximum) of :attr:`SphereErrors.red_ratio`.
CONSTANT_RED_BAND = (0.02, 0.20)

#: Rec. 709 luminance weights.
_LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


@dataclass(frozen=True)
class SphereErrors:
    """Errors of one mode's frame (see the module notes).

    Attributes
    ----------
    rmse : float
        Linear radiance.
    red_ratio : float
        mean(R) / mean(G) over Lambert's 2-20 % luminance band.
    """

    rmse: float
    red_ratio: float


def _sphere(scene):
    spheres = [item for item in scene.objects if item.mesh == "sphere" and item.kind == "skin"]
    lights = [light for light in scene.lights if light.type == "directional"]
    if len(spheres) != 1 or len(lights) != 1 or len(scene.lights) != 1 or scene.probe is not None:
        raise DermisError(
            f"scene {scene.name}: the exact answer needs one skin sphere, one directional light, no probe"
        )
    return spheres[0], lights[0]


def exact_sphere_frame(scene, result, profile_) -> tuple[np.ndarray, np.ndarray]:
    """(exact diffuse radiance (H, W, 3), skin mask (H, W)) for a frame rendered with ``aovs=True``."""
    from dermis.reference.sphere_quadrature import sphere_table

    sphere, light = _sphere(scene)
    radius = float(sphere.shape.get("radius", 1.0))
    mask = np.abs(result.aovs["albedo"][..., 3] - 1.0) < 0.5
    offset = result.aovs["position"][..., :3].astype(np.float64) - np.asarray(sphere.position, float)
    normal = offset / np.maximum(np.linalg.norm(offset, axis=-1, keepdims=True), 1e-30)
    towards = -np.asarray(light.direction, float)
    towards /= np.linalg.norm(towards)
    table = sphere_table(profile_, radius)
    radiance = np.asarray(light.color, float) * light.intensity
    exact = np.asarray(sphere.albedo, float) * radiance * table(normal @ towards)
    return np.where(mask[..., None], exact, 0.0), mask


def sphere_frame_errors(modes, size: int = 192, scene="sphere", profile="dEon2007", renderer=None, **options) -> dict:
    """Render ``modes`` (plus ``lambert``) on a sphere scene with specular off and measure them.

    Parameters
    ----------
    modes : sequence of str or (label, mode, keyword arguments)
        Modes of :data:`dermis.render.MODES`; a tuple gives a row label and extra keyword
        arguments of :func:`dermis.render.pipeline.render` (e.g. ``{"lut_geometry": "sphere"}``)
        or a ``"scene"`` callable turning the scene into a variant (``Scene.with_settings``).
    size : int
        Frame width and height, pixels.
    scene : str or Scene
        A scene with one skin sphere and one directional light (default the built-in ``sphere``).
    profile : str or Profile
    renderer : Renderer, optional
        Default: the process's shared renderer.

    Returns
    -------
    dict
        Label -> :class:`SphereErrors`; ``"lambert"`` is always present.
    """
    from dermis.profiles import profile as resolve_profile
    from dermis.render.pipeline import render, shared_renderer
    from dermis.render.scene import load_scene

    renderer = renderer or shared_renderer()
    profile_ = resolve_profile(profile)
    base = load_scene(scene).with_material(specular=0.0)
    rows: list[tuple] = [("lambert", "lambert", {})]  # (label, mode, render options)
    for entry in modes:
        rows.append((entry, entry, {}) if isinstance(entry, str) else tuple(entry))
    frames = {}
    for label, mode, keywords in rows:
        keywords = dict(keywords)
        variant = keywords.pop("scene", None)
        row_scene = variant(base) if variant is not None else base
        frames[label] = (
            row_scene,
            render(renderer, row_scene, mode, False, "none", size, profile_, aovs=True, **keywords),
        )
    exact, mask = exact_sphere_frame(base, frames["lambert"][1], profile_)
    lambert = frames["lambert"][1].linear
    luminance = lambert @ _LUMINANCE
    peak = float(luminance[mask].max())
    band = mask & (luminance >= CONSTANT_RED_BAND[0] * peak) & (luminance <= CONSTANT_RED_BAND[1] * peak)
    errors = {}
    for label, (_, result) in frames.items():
        if not np.array_equal(np.abs(result.aovs["albedo"][..., 3] - 1.0) < 0.5, mask):
            raise DermisError(f"{label}: the frame covers other pixels than lambert's")
        difference = (result.linear - exact)[mask]
        rmse = float(np.sqrt(np.mean(difference**2)))
        red = float(result.linear[band][:, 0].mean() / result.linear[band][:, 1].mean())
        errors[label] = SphereErrors(rmse, red)
    return errors
