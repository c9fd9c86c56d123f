"""The scene's SH light probe: its coefficients, and the skin ZH table.

The probe's order-2 radiance SH is the sum of :func:`dermis.sh.sh_sphere_light` over the scene's
emissive spheres, seen from the probe's position (the 2017 blog post's "emissive sphere and one
light probe"), plus an optional environment map and optional explicit coefficients. The skin
transfer (:func:`dermis.bake.zh.bake_zh`, exact sphere band factors) is uploaded as a width x 3
texture of z_l / z_l(Lambert), the layout ``common_sh.glsl`` reads.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from dermis.errors import DermisError
from dermis.render.frame import profile_key
from dermis.shaders.codes import TEXTURE_UNITS

#: Curvature texels of the skin ZH table.
CONSTANT_ZH_TEXELS = 256


def probe_sh(scene) -> np.ndarray:
    """Radiance SH (9, 3) of the scene's probe (linear, float64).

    The sum of the probe's explicit coefficients, the projection of its environment map
    (:func:`dermis.sh.sh_project`, once per file, turned by ``rotation`` and scaled by
    ``intensity``) and its emitter spheres seen from its position, times the probe's band window.
    """
    from dermis.sh import sh_sphere_light, sh_window
    from dermis.sh.basis import DATA_SH_BAND

    if scene.probe is None:
        raise DermisError(f"scene {scene.name} has no [probe]")
    sh = np.zeros((9, 3))
    if scene.probe.sh is not None:
        sh += np.asarray(scene.probe.sh)
    if scene.probe.environment is not None:
        from dermis.sh.rotation import sh_rotate_y

        projected = _environment_sh(str(scene.probe.environment))
        sh += scene.probe.intensity * sh_rotate_y(projected, scene.probe.rotation)
    for emitter in scene.emitters:
        offset = np.subtract(emitter.position, scene.probe.position)
        sh += sh_sphere_light(offset, emitter.radius, emitter.radiance)
    return sh * sh_window(scene.probe.window)[DATA_SH_BAND][:, None]


@lru_cache(maxsize=8)
def _environment_sh(path: str) -> np.ndarray:
    # Projected once per file: turning the environment only rotates these coefficients.
    from dermis.sh import sh_project

    return sh_project(path)


def skin_zh_texture(profile_, kappa_max: float) -> np.ndarray:
    """The probe pass's ZH table: :func:`dermis.bake.zh.zh_texture_image` of the exact (sphere) ZH LUT."""
    from dermis.bake.zh import bake_zh, zh_texture_image

    return zh_texture_image(bake_zh(profile_, CONSTANT_ZH_TEXELS, kappa_max))


def probe_uniforms(renderer, program, scene, probe: str, profile_, kappa_max: float) -> None:
    """Set ``u_probe_sh`` (and for ``"skin-zh"`` the ZH table) on ``program`` (a :class:`dermis.render.gpu.Program`)."""
    sh = probe_sh(scene).astype(np.float32)
    program.set("u_probe_sh", sh.tobytes())
    if probe == "skin-zh":
        texture = renderer.cached(
            ("zh", profile_key(profile_), kappa_max),
            lambda: renderer.float_texture(skin_zh_texture(profile_, kappa_max)),
        )
        unit = TEXTURE_UNITS["skin_zh_lut"]
        texture.use(location=unit)
        program.set("u_skin_zh_lut", unit)
        program.set("u_curvature_max", kappa_max)
