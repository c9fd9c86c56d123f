"""Pre-integration over a sphere for any profile: polar quadrature with the azimuth in closed form.

A point P of a sphere of radius r sees the light at angle theta from its normal. A point Q at
geodesic angle a from P and azimuth b has N_Q.L = cos(theta) cos(a) + sin(theta) sin(a) cos(b),
chord 2 r sin(a / 2) and area element r^2 sin(a) da db. The azimuthal integral of
max(0, A + B cos b) is 2 pi A if A >= B, 0 if A <= -B, and 2 (A b0 + B sin b0) with
b0 = acos(-A / B) otherwise (Penner & Borshukov 2011), so

    D(theta) = Int_0^pi f(a, theta) R(2 r sin(a/2)) sin(a) da / Int_0^pi R(2 r sin(a/2)) sin(a) da,

with f the azimuthal mean. f has 3/2-power kinks where the lit region starts to be cut, at
a = |pi/2 - theta|, pi/2 + theta and 3 pi/2 - theta; they are panel ends of a composite rule whose
cosine substitution makes the integrand smooth there, and the panels are graded towards a = 0 to
resolve profiles that are sharp there.
"""

from __future__ import annotations

import numpy as np

from dermis.bake._quadrature import composite_rule, graded_breaks

#: Nodes per panel of the polar rule.
_ORDER = 10


def azimuthal_mean(cos_a: np.ndarray, sin_a: np.ndarray, cos_theta: np.ndarray, sin_theta: np.ndarray):
    """(1 / 2 pi) Int_0^{2 pi} max(0, A + B cos b) db with A = cos(theta) cos(a), B = sin(theta) sin(a)."""
    along = cos_theta * cos_a
    across = sin_theta * sin_a
    safe = np.where(across > 0.0, across, 1.0)
    cut = np.arccos(np.clip(-along / safe, -1.0, 1.0))
    partial = (along * cut + across * np.sin(cut)) / np.pi
    return np.where(along >= across, along, np.where(along <= -across, 0.0, partial))


def sphere_general(reflectance, support_mm: float, radius_mm: float, theta: np.ndarray) -> np.ndarray:
    """D on a sphere for one radius, any profile.

    Parameters
    ----------
    reflectance : callable
        ``reflectance(distance)`` -> (..., 3): the 2-D profile R at distances in mm.
    support_mm : float
        Distance beyond which R is negligible (mm).
    radius_mm : float
        Sphere radius r in mm.
    theta : ndarray, shape (m,)
        Angles between the normal and the light, radians in [0, pi].

    Returns
    -------
    ndarray, shape (m, 3), float64
    """
    half_chord = support_mm / (2.0 * radius_mm)
    a_max = np.pi if half_chord >= 1.0 else 2.0 * np.arcsin(half_chord)
    grid = graded_breaks(a_max, smallest=1e-10, ratio=1.5)
    kinks = np.stack([np.abs(0.5 * np.pi - theta), 0.5 * np.pi + theta, 1.5 * np.pi - theta], axis=-1)
    breaks = np.concatenate([np.broadcast_to(grid, (theta.size, grid.size)), np.minimum(kinks, a_max)], axis=-1)
    breaks.sort(axis=-1)
    a, weights = composite_rule(breaks, _ORDER, cosine_substitution=True)  # (m, q)
    kernel = reflectance(2.0 * radius_mm * np.sin(0.5 * a)) * (np.sin(a) * weights)[..., None]  # (m, q, 3)
    lit = azimuthal_mean(np.cos(a), np.sin(a), np.cos(theta)[:, None], np.sin(theta)[:, None])
    return np.einsum("mq,mqc->mc", lit, kernel) / kernel.sum(axis=1)
