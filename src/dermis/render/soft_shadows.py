"""Soft shadows from a light's physical size, and Penner's penumbra scattering on skin.

The lighting pass calls :func:`light_shadow_uniforms` for every shadow-casting light (the light's
size and the nearest distance an occluder can have, for ``common_shadow.glsl``'s percentage-closer
soft shadows, Fernando 2005) and, when :func:`penumbra_enabled`, compiles ``lighting.frag`` with
``PENUMBRA 1`` and binds the scattered-shadow LUT with :func:`penumbra_uniforms`.

The LUT is :func:`dermis.bake.penumbra.bake_penumbra` of the render's profile with NVIDIA
FaceWorks' sharpening s = 10 (Reed 2014): it models a smoothstep penumbra of width W in the middle
of a filter s W wide. The shader takes W from the soft shadow (the penumbra's width on the skin),
at least :data:`CONSTANT_PENUMBRA_MIN_WIDTH`, so the LUT's rows need 1/(s W) only up to
1 / (s x 1 mm): :data:`CONSTANT_PENUMBRA_MAX_INVERSE_WIDTH`. How far from an edge a point lies is
found by a second filter W + 2 :func:`penumbra_reach` wide, the profile's own reach.

References
----------
.. [1] Fernando, R. (2005). Percentage-closer soft shadows. SIGGRAPH 2005 Sketches.
.. [2] Penner, E., Borshukov, G. (2011). Pre-integrated skin shading. GPU Pro 2, 41-55.
.. [3] Reed, N. (2014). NVIDIA FaceWorks (SDK and GDC 2014 presentation).
"""

from __future__ import annotations

import numpy as np

from dermis.bake.penumbra import CONSTANT_FACEWORKS_SHARPENING

#: Modes whose skin uses Penner's penumbra: the pre-integrated ones of Penner & Borshukov (2011).
#: The screen-space SSS modes scatter shadow edges with the rest of the light; ``lambert`` and
#: ``ue4_preintegrated`` (UE4 has no shadow pre-integration) keep the unscattered soft shadow.
PENUMBRA_MODES = ("preintegrated", "preintegrated_normal_blur")
#: Sharpening of the baked LUT (FaceWorks' default).
CONSTANT_PENUMBRA_SHARPENING = CONSTANT_FACEWORKS_SHARPENING
#: Narrowest penumbra the LUT models, mm: narrower ones scatter as this one. With s = 10 the
#: filter is then at least 10 mm wide, where the LUT's value at its border, the part of the kernel
#: it cannot place, is below 0.3 % for d'Eon & Luebke's skin.
CONSTANT_PENUMBRA_MIN_WIDTH = 1.0
#: Widest penumbra on the skin that is scattered, mm; the correction fades out from half of it. For
#: d'Eon & Luebke's skin the LUT's largest correction (red) is 3.4 % at 8 mm and 1.1 % at 16 mm.
CONSTANT_PENUMBRA_MAX_WIDTH = 16.0
#: 1/mm at the LUT's last row: 1 / (s x the narrowest penumbra).
CONSTANT_PENUMBRA_MAX_INVERSE_WIDTH = 1.0 / (CONSTANT_PENUMBRA_SHARPENING * CONSTANT_PENUMBRA_MIN_WIDTH)
#: LUT texels: along p (the sharpened ramp spans 1/s of it: 25 texels) and along 1/w.
CONSTANT_PENUMBRA_LUT_WIDTH = 256
CONSTANT_PENUMBRA_LUT_HEIGHT = 32


def penumbra_enabled(scene, mode: str) -> bool:
    """Whether skin's shadow edges get Penner's penumbra scattering in this render."""
    return bool(scene.settings.penumbra) and mode in PENUMBRA_MODES and any(light.shadows for light in scene.lights)


def shadow_near(light, centre, radius: float) -> float:
    """The smallest light distance (mm, the shadow map's metric) any occluder of the scene can have.

    Parameters
    ----------
    light : dermis.render.scene.Light
    centre : array_like, shape (3,)
        Centre of a sphere around the scene, mm.
    radius : float
        Its radius, mm.
    """
    if light.type == "directional":
        # The shadow pass puts the map's origin 1.5 radii before the centre along the light.
        return 0.5 * radius
    return max(float(np.linalg.norm(np.asarray(light.position, float) - np.asarray(centre, float))) - radius, 0.0)


def light_shadow_uniforms(program, light, centre, radius: float) -> None:
    """``u_light_size`` and ``u_shadow_near`` of common_shadow.glsl for one light."""
    program.set("u_light_size", float(light.size))
    program.set("u_shadow_near", shadow_near(light, centre, radius))


def penumbra_texture(renderer, profile_):
    """The penumbra LUT of a profile as a texture (baked once per profile)."""
    from dermis.bake.penumbra import bake_penumbra
    from dermis.render.frame import profile_key

    def build():
        lut = bake_penumbra(
            profile_,
            CONSTANT_PENUMBRA_LUT_WIDTH,
            CONSTANT_PENUMBRA_LUT_HEIGHT,
            max_inverse_width=CONSTANT_PENUMBRA_MAX_INVERSE_WIDTH,
            sharpening=CONSTANT_PENUMBRA_SHARPENING,
        )
        return renderer.float_texture(lut)

    return renderer.cached(("penumbra", profile_key(profile_)), build)


#: Fraction of the profile's line-integrated kernel left beyond the reach (both sides together).
CONSTANT_PENUMBRA_REACH_TAIL = 0.01


def penumbra_reach(profile_) -> float:
    """The distance (mm) beyond which less than 1 % of the profile's line integral K lies (both
    sides, the widest channel): how far from a shadow edge scattering is followed."""
    # Midpoint rule on 0..64 mm (K is even; Burley's K has a log singularity at 0, never sampled).
    step = 64.0 / 16384
    centres = (np.arange(16384) + 0.5) * step
    kernel = np.asarray(profile_.line_integrated(centres), dtype=np.float64)  # (n, 3)
    ends = np.arange(1, 16385) * step
    cumulative = np.cumsum(kernel * step, axis=0)
    tail = 1.0 - cumulative / cumulative[-1]
    return float(max(np.interp(CONSTANT_PENUMBRA_REACH_TAIL, tail[::-1, c], ends[::-1]) for c in range(3)))


def penumbra_uniforms(renderer, program, profile_, unit: int) -> None:
    """Bind the penumbra LUT to texture ``unit`` and set its uniforms (lighting.frag, PENUMBRA 1)."""
    from dermis.render.frame import profile_key

    penumbra_texture(renderer, profile_).use(location=unit)
    program.set("u_penumbra_lut", unit)
    program.set("u_penumbra_max_inverse_width", CONSTANT_PENUMBRA_MAX_INVERSE_WIDTH)
    program.set("u_penumbra_sharpening", CONSTANT_PENUMBRA_SHARPENING)
    program.set("u_penumbra_min_width", CONSTANT_PENUMBRA_MIN_WIDTH)
    program.set(
        "u_penumbra_reach", renderer.cached(("penumbra reach", profile_key(profile_)), lambda: penumbra_reach(profile_))
    )
    program.set("u_penumbra_max_width", CONSTANT_PENUMBRA_MAX_WIDTH)
