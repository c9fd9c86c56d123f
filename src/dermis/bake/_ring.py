"""Penner's ring integral for any profile, by indefinite integrals of the kernel.

For a ring (cylinder cross-section) of radius r lit at angle theta from its normal,

    D(theta) = Int sat(cos(theta + x)) K(2 r sin(|x| / 2)) dx / Int K(2 r sin(|x| / 2)) dx,

with K the line-integrated profile. The lit set is the interval [a, b] = [-pi/2 - theta,
pi/2 - theta] (mod 2 pi) and cos(theta + x) = cos(theta) cos(x) - sin(theta) sin(x), so

    D = (cos(theta) Int_a^b K cos x dx - sin(theta) Int_a^b K sin x dx) / Int K dx.

The three indefinite integrals depend on r only; they are sampled once per radius on panels graded
towards x = 0 (Burley's line-integrated kernel has a log singularity there) and read back at every
texel's interval ends (:class:`ChebyshevCumulative`).
"""

from __future__ import annotations

import numpy as np

from dermis.bake._quadrature import ChebyshevCumulative, graded_breaks


def _angular_support(support_mm: float, radius_mm: float, limit: float) -> float:
    """Largest |x| (radians, <= limit) at which the kernel can be non-negligible."""
    half_chord = support_mm / (2.0 * radius_mm)
    return limit if half_chord >= 1.0 else min(limit, 2.0 * np.arcsin(half_chord))


def ring_general(kernel, support_mm: float, radius_mm: float, theta: np.ndarray, half_range: float = np.pi):
    """D on a ring for one radius, any kernel.

    Parameters
    ----------
    kernel : callable
        ``kernel(chord)`` -> (..., 3): the line-integrated profile at chord lengths in mm.
    support_mm : float
        Chord beyond which the kernel is negligible (mm).
    radius_mm : float
        Ring radius r in mm.
    theta : ndarray, shape (m,)
        Angles between the normal and the light, radians in [0, pi].
    half_range : float
        The ring is integrated over [-half_range, half_range]: pi for the full circle, pi/2 for the
        range printed in Penner & Borshukov (2011).

    Returns
    -------
    ndarray, shape (m, 3), float64
    """
    x_max = _angular_support(support_mm, radius_mm, half_range)

    def moments(x):
        k = kernel(2.0 * radius_mm * np.sin(0.5 * x))  # (P, n, 3)
        return np.concatenate([k * np.cos(x)[..., None], k * np.sin(x)[..., None], k], axis=-1)

    cumulative = ChebyshevCumulative(moments, graded_breaks(x_max))
    total = cumulative.total

    def cosine_moment(y):  # odd in y
        return np.sign(y)[..., None] * cumulative(np.abs(y))[..., 0:3]

    def sine_moment(y):  # even in y
        return cumulative(np.abs(y))[..., 3:6]

    b = 0.5 * np.pi - theta
    a = -0.5 * np.pi - theta
    if half_range < np.pi:
        # Only [-half_range, b] of the lit interval lies on the integrated arc.
        a = np.full_like(theta, -half_range)
    wraps = a < -np.pi
    a_wrapped = np.where(wraps, a + 2.0 * np.pi, a)
    cos_part = cosine_moment(b) - cosine_moment(a_wrapped) + wraps[:, None] * (2.0 * total[0:3])
    sin_part = sine_moment(b) - sine_moment(a_wrapped)
    lit = np.cos(theta)[:, None] * cos_part - np.sin(theta)[:, None] * sin_part
    return np.maximum(lit, 0.0) / (2.0 * total[6:9])
