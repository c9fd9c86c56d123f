"""Analytic lights as radiance SH: a directional light and a uniform cone (sphere or disc emitter).

Both are zonal about their direction, so their SH is their zonal coefficients rotated to the light
(:func:`dermis.sh.basis.zonal_to_sh`).

**Directional light.** A delta of radiance whose integral (radiance x solid angle) is E, the
irradiance it gives a surface facing it: L_lm = E Y_lm(d). With band-2 Lambert irradiance a light of
E = 1 gives 1.0625 at the light and 0.09375 at the terminator (exact: 1/4 + 1/2 + 5/16 and
1/4 - 5/32) instead of 1 and 0.

**Uniform cone of half-angle alpha** (a sphere of radius R seen from distance D > R has
sin(alpha) = R / D; a disc of radius R facing the receiver at distance D has tan(alpha) = R / D),
radiance L inside. Its zonal coefficients, with c = cos(alpha) and 1 - c = Omega / 2 pi, are exact:

    z_0 = sqrt(pi) (1 - c)
    z_1 = sqrt(3 pi) (1 - c^2) / 2
    z_2 = sqrt(5 pi) c (1 - c^2) / 2

from z_l = 2 pi c_l Int_c^1 P_l(mu) dmu. As alpha -> 0 with L Omega = E held fixed the cone becomes
the directional light above.

References
----------
.. [1] Sloan, P.-P. (2008). Stupid spherical harmonics (SH) tricks. GDC. Section "Zonal
   harmonics": rotating zonal coefficients to an axis, z_l sqrt(4 pi / (2l + 1)) Y_lm(d). The
   cone's coefficients above are integrated here in closed form from that definition.
.. [2] Ramamoorthi, R., Hanrahan, P. (2001). An efficient representation for irradiance environment
   maps. SIGGRAPH 2001.
"""

from __future__ import annotations

import numpy as np

from dermis.errors import DermisError
from dermis.sh.basis import (
    DATA_ZH_NORMALISATION,
    sh_basis,
    unit_directions,
    zonal_to_sh,
)
from dermis.validation import LIGHT, Range, real, reals, rgb

#: Accepted cone sizes: cosine of the half-angle, the half-angle (rad) and the solid angle (sr).
COS_HALF_ANGLE = Range(-1.0, 1.0, high_open=True)
HALF_ANGLE_RAD = Range(0.0, np.pi, "rad", low_open=True)
SOLID_ANGLE_SR = Range(0.0, 4.0 * np.pi, "sr", low_open=True)


def _one_direction(direction) -> np.ndarray:
    direction = unit_directions(direction, "direction")
    if direction.shape != (3,):
        raise DermisError(f"direction must be one vector of shape (3,), got {direction.shape}")
    return direction


def sh_directional_light(direction, irradiance=1.0) -> np.ndarray:
    """Radiance SH of a directional light, shape (9, 3).

    Parameters
    ----------
    direction : array_like, shape (3,)
        Direction towards the light (normalised here).
    irradiance : float or array_like of shape (3,)
        Irradiance E on a surface facing the light (radiance x solid angle of the source), RGB.
    """
    return sh_basis(_one_direction(direction))[:, None] * rgb(irradiance, "irradiance", LIGHT)[None, :]


def zh_cone(cos_half_angle=None, solid_angle=None) -> np.ndarray:
    """Zonal coefficients of the indicator of a cone about +axis, shape (3,).

    Give either ``cos_half_angle`` c in [-1, 1) or ``solid_angle`` Omega = 2 pi (1 - c) in
    (0, 4 pi] (sr); the solid angle form keeps full precision for tiny sources.
    """
    if (cos_half_angle is None) == (solid_angle is None):
        raise DermisError("give exactly one of half_angle and solid_angle for a cone light")
    if solid_angle is not None:
        solid_angle = real(solid_angle, "solid_angle", SOLID_ANGLE_SR)
        one_minus_c = solid_angle / (2.0 * np.pi)
        c = 1.0 - one_minus_c
    else:
        c = real(cos_half_angle, "cos_half_angle", COS_HALF_ANGLE)
        one_minus_c = 1.0 - c
    one_minus_c2 = one_minus_c * (1.0 + c)
    integrals = np.array([one_minus_c, 0.5 * one_minus_c2, 0.5 * c * one_minus_c2])  # Int_c^1 P_l
    return 2.0 * np.pi * DATA_ZH_NORMALISATION * integrals


def sh_cone_light(direction, radiance=1.0, half_angle=None, solid_angle=None) -> np.ndarray:
    """Radiance SH of a uniform emitter that fills a cone (a sphere or a facing disc), shape (9, 3).

    Parameters
    ----------
    direction : array_like, shape (3,)
        Direction of the cone's axis (towards the emitter's centre).
    radiance : float or array_like of shape (3,)
        Radiance L of the emitter, RGB.
    half_angle : float, optional
        Half-angle alpha of the cone, radians, in (0, pi].
    solid_angle : float, optional
        Solid angle Omega = 2 pi (1 - cos(alpha)), sr, instead of ``half_angle``.
    """
    radiance = rgb(radiance, "radiance", LIGHT)
    if half_angle is not None:
        if solid_angle is not None:
            raise DermisError("give exactly one of half_angle and solid_angle for a cone light")
        half_angle = real(half_angle, "half_angle", HALF_ANGLE_RAD)
        solid_angle = 4.0 * np.pi * np.sin(0.5 * half_angle) ** 2
    zonal = zh_cone(solid_angle=solid_angle)
    return zonal_to_sh(zonal, _one_direction(direction)) * radiance[None, :]


def sh_sphere_light(center, radius: float, radiance=1.0) -> np.ndarray:
    """Radiance SH, seen from the origin, of a uniformly emitting sphere, shape (9, 3).

    Parameters
    ----------
    center : array_like, shape (3,)
        Centre of the sphere relative to the receiver (any length unit).
    radius : float
        Radius of the sphere in the same unit, smaller than ``|center|``.
    radiance : float or array_like of shape (3,)
        Radiance of the sphere's surface, RGB.
    """
    center = reals(center, "center", Range(-1e150, 1e150), shape=(3,))
    distance = float(np.linalg.norm(center))
    radius = real(radius, "radius", Range(0.0, 1e150, low_open=True))
    if not radius < distance:
        raise DermisError("the sphere light must lie outside the receiver: 0 < radius < |center|")
    sin_alpha = radius / distance
    # 1 - cos(alpha) = sin^2 / (1 + cos) keeps precision for small, far spheres.
    one_minus_c = sin_alpha**2 / (1.0 + np.sqrt(1.0 - sin_alpha**2))
    return sh_cone_light(center, radiance, solid_angle=2.0 * np.pi * one_minus_c)
