"""Pre-integration over a sphere: a polar quadrature for any profile and a closed-form path for
Gaussian sums.

A point P of a sphere of radius r sees the light at angle theta from its normal. A point Q at
geodesic angle a from P and azimuth b has N_Q.L = cos(theta) cos(a) + sin(theta) sin(a) cos(b),
chord 2 r sin(a / 2) and area element r^2 sin(a) da db.

Any profile (:func:`sphere_general`). The azimuthal integral of max(0, A + B cos b) is 2 pi A if
A >= B, 0 if A <= -B, and 2 (A b0 + B sin b0) with b0 = acos(-A / B) otherwise, so

    D(theta) = Int_0^pi f(a, theta) R(2 r sin(a/2)) sin(a) da / Int_0^pi R(2 r sin(a/2)) sin(a) da,

with f the azimuthal mean. Where the whole azimuthal circle is lit, f = cos(theta) cos(a), whose
share is an indefinite integral of the kernel read back per texel; only the band
|pi/2 - theta| < a < min(pi/2 + theta, 3 pi/2 - theta) that the terminator cuts needs a per-texel
rule. f has 3/2-power kinks at the band's ends; they are panel ends of a composite rule whose
cosine substitution makes the integrand smooth there, and the panels are graded towards a = 0 to
resolve profiles that are sharp there (about 6e-10 from adaptive quadrature for the registered
profiles).

Gaussian sums. One 2-D Gaussian of variance v is exp(k (cos a - 1)), k = r^2 / v: a von
Mises-Fisher lobe about the normal. Its total is proportional to 1 - e^{-2k}, and by the
Funk-Hecke theorem it multiplies the Legendre coefficient a_l of saturate(mu) by
I_{l+1/2}(k) / I_{1/2}(k), exact and cheap while k < SERIES_LIMIT. For larger k, slice the sphere
by planes parallel to the plane of N and L: at latitude psi out of that plane the slice is a ring
on which the lobe is a von Mises density of concentration k cos(psi), and N_Q.L carries a factor
cos(psi). So the sphere is an average of ring answers,

    D = k / (1 - e^{-2k}) Int cos^2(psi) I0e(k cos psi) e^{k (cos psi - 1)} D_ring(theta, k cos psi) dpsi,

and s = sqrt(2k) sin(psi/2) makes the weight exactly e^{-s^2}: Gauss-Hermite in s with
HERMITE_NODES nodes reproduces the sphere to 2e-12 at k = 64 and better above (checked against
adaptive quadrature). Each node is a ring lobe handled by the ring's terminator window.

References
----------
.. [1] Penner, E., Borshukov, G. (2011). Pre-integrated skin shading. GPU Pro 2. The sphere
   integral and its closed-form azimuth.
.. [2] Mardia, K. V., Jupp, P. E. (2000). Directional Statistics. Wiley. The von Mises-Fisher
   density on the sphere and its Legendre moments (sec. 9.3).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import i0e

from dermis._jit import jit
from dermis.bake._quadrature import (
    ChebyshevCumulative,
    gauss_legendre_unit,
    graded_breaks,
)
from dermis.bake._quadrature_series import (
    bessel_ratios,
    clamped_cosine_legendre,
    legendre_table,
)
from dermis.bake._ring import FOURIER_ORDER, SERIES_LIMIT

#: Nodes per panel of the polar rule.
_ORDER = 12

#: Smallest panel of the profile's interpolant in distance, as a fraction of the support: there
#: a 1/r-singular profile times the area element sin(a) has a negligible share.
_PROFILE_SMALLEST = 1e-15


def azimuthal_mean(cos_a: np.ndarray, sin_a: np.ndarray, cos_theta: np.ndarray, sin_theta: np.ndarray):
    """(1 / 2 pi) Int_0^{2 pi} max(0, A + B cos b) db with A = cos(theta) cos(a), B = sin(theta) sin(a)."""
    along = cos_theta * cos_a
    across = sin_theta * sin_a
    safe = np.where(across > 0.0, across, 1.0)
    cut = np.arccos(np.clip(-along / safe, -1.0, 1.0))
    partial = (along * cut + across * np.sin(cut)) / np.pi
    return np.where(along >= across, along, np.where(along <= -across, 0.0, partial))


def sphere_general(reflectance, support_mm: float, radius_mm: np.ndarray, theta: np.ndarray):
    """D on a sphere at several radii, any profile.

    The polar range splits where f changes form. With w(a) = R(2 r sin(a/2)) sin(a):
    a in [0, pi/2 - theta] and [3 pi/2 - theta, pi] are fully lit (f = cos(theta) cos(a)), so their
    share is cos(theta) times an indefinite integral of w cos(a) read back per texel
    (:class:`ChebyshevCumulative`); a in [|pi/2 - theta|, min(pi/2 + theta, 3 pi/2 - theta)] is cut
    by the terminator and is integrated per texel, on the graded panels that fall inside it, with
    the cosine substitution at its kinked ends and w read from the same Chebyshev interpolant
    (:func:`_terminator_band`); the rest is dark.

    Parameters
    ----------
    reflectance : callable
        ``reflectance(distance)`` -> (..., 3): the 2-D profile R at distances in mm.
    support_mm : float
        Distance beyond which R is negligible (mm).
    radius_mm : ndarray, shape (R,)
        Sphere radii r in mm.
    theta : ndarray, shape (m,)
        Angles between the normal and the light, radians in [0, pi].

    Returns
    -------
    values : ndarray, shape (R, m, 3), float64
        D at each radius and theta.
    first_moment : ndarray, shape (R, 3)
        Int w cos a da / Int w da, so that D(pi - theta) = D(theta) - first_moment cos(theta).
    """
    radius_mm = np.asarray(radius_mm, dtype=np.float64)
    half_chord = support_mm / (2.0 * radius_mm)
    a_max = np.where(half_chord >= 1.0, np.pi, 2.0 * np.arcsin(np.minimum(half_chord, 1.0)))  # (R,)
    pattern = graded_breaks(1.0, smallest=1e-6)  # the panels of row r are pattern * a_max[r]

    # No distance exceeds the support: R is sampled once on panels graded towards 0 (it may be
    # 1/r-singular there) and its interpolant read at every radius's nodes.
    profile_table = ChebyshevCumulative(reflectance, graded_breaks(support_mm, smallest=_PROFILE_SMALLEST))

    def lit_moments(a):  # a (R, P, n)
        w = profile_table.interpolate(2.0 * radius_mm[:, None, None] * np.sin(0.5 * a)) * np.sin(a)[..., None]
        return np.concatenate([w * np.cos(a)[..., None], w], axis=-1)

    cumulative = ChebyshevCumulative(lit_moments, pattern, scale=a_max)
    total = cumulative.total  # (R, 6): Int w cos a, Int w
    limit = a_max[:, None]
    lit_ends = np.stack([np.clip(0.5 * np.pi - theta, 0.0, limit), np.clip(1.5 * np.pi - theta, 0.0, limit)], axis=1)
    lit_parts = cumulative(lit_ends)[..., :3]  # (R, 2, m, 3)
    result = np.cos(theta)[:, None] * (lit_parts[:, 0] + total[:, None, :3] - lit_parts[:, 1])  # (R, m, 3)
    cut_lo = np.minimum(np.abs(0.5 * np.pi - theta), limit)  # (R, m)
    cut_hi = np.minimum(np.minimum(0.5 * np.pi + theta, 1.5 * np.pi - theta), limit)
    nodes, weights = gauss_legendre_unit(_ORDER, cosine_substitution=True)
    kernel_series = np.ascontiguousarray(np.moveaxis(cumulative.interpolant[..., 3:], -1, -2))  # (R, P, 3, n)
    band = _terminator_band(
        kernel_series, pattern, a_max, theta, cut_lo, cut_hi, np.asarray(nodes), np.asarray(weights)
    )
    return (result + band) / total[:, None, 3:], total[:, :3] / total[:, 3:]


@jit(nogil=True)
def _azimuthal_mean(along, across):
    """:func:`azimuthal_mean` of one node from A = cos(theta) cos(a) and B = sin(theta) sin(a)."""
    if along >= across:
        return along
    if along <= -across:
        return 0.0
    cut = math.acos(min(max(-along / across, -1.0), 1.0))
    return (along * cut + across * math.sin(cut)) / math.pi


@jit(nogil=True)
def _terminator_band(kernel_series, pattern, a_max, theta, lo, hi, unit_nodes, unit_weights):
    """Int_lo^hi f(a, theta) w(a) da for every row r and texel i, shape (R, m, 3).

    Row r's kernel w is read from its Chebyshev series on the panels pattern * a_max[r]
    (``kernel_series`` (R, P, 3, n), coefficients last); the band [lo[r, i], hi[r, i]] is cut at
    those panels' ends, and each piece gets the cosine-substituted rule (unit_nodes,
    unit_weights) on [0, 1], smooth at the band's kinked ends.

    On a piece of panel p, sum_k weight_k f(a_k) w(a_k) = sum_j c_j V_j with c the panel's
    Chebyshev coefficients of w and V_j = sum_k weight_k f(a_k) T_j(t_k). V depends on the texel
    and the piece but not on the row's kernel, so it is computed once for all rows that share
    a_max (every row whose support reaches round the sphere, a_max = pi), and each row costs one
    short dot product per piece.
    """
    rows, count = lo.shape
    panels, nodes, terms = pattern.size - 1, unit_nodes.size, kernel_series.shape[3]
    out = np.zeros((rows, count, 3))
    moments = np.empty((count, panels, terms))
    stamp = np.full((count, panels), -1)
    ends = np.zeros((count, panels, 2))
    epoch = -1
    for r in range(rows):
        scale = a_max[r]
        if r == 0 or scale != a_max[r - 1]:
            epoch += 1
        for i in range(count):
            if hi[r, i] <= lo[r, i]:
                continue
            cos_theta, sin_theta = math.cos(theta[i]), math.sin(theta[i])
            u_lo, u_hi = lo[r, i] / scale, hi[r, i] / scale
            p = min(max(np.searchsorted(pattern, u_lo, side="right") - 1, 0), panels - 1)
            while True:
                left, right = max(pattern[p], u_lo), min(pattern[p + 1], u_hi)
                if right > left:
                    if stamp[i, p] != epoch or ends[i, p, 0] != left or ends[i, p, 1] != right:
                        stamp[i, p], ends[i, p, 0], ends[i, p, 1] = epoch, left, right
                        middle = 0.5 * (pattern[p] + pattern[p + 1])
                        half = 0.5 * (pattern[p + 1] - pattern[p])
                        moments[i, p, :] = 0.0
                        for k in range(nodes):
                            u = left + (right - left) * unit_nodes[k]
                            a = u * scale
                            weight = _azimuthal_mean(cos_theta * math.cos(a), sin_theta * math.sin(a))
                            if weight == 0.0:
                                continue
                            weight *= (right - left) * scale * unit_weights[k]
                            t = min(max((u - middle) / half, -1.0), 1.0)
                            previous, current = 1.0, t
                            moments[i, p, 0] += weight
                            moments[i, p, 1] += weight * t
                            for j in range(2, terms):
                                previous, current = current, 2.0 * t * current - previous
                                moments[i, p, j] += weight * current
                    for c in range(3):
                        total = 0.0
                        for j in range(terms):
                            total += kernel_series[r, p, c, j] * moments[i, p, j]
                        out[r, i, c] += total
                if right >= u_hi or p == panels - 1:
                    break
                p += 1
    return out


# ----------------------------------------------------------------------------- Gaussian sums

#: Gauss-Hermite nodes of the latitude average.
HERMITE_NODES = 6

_LEGENDRE_ORDERS, _LEGENDRE_COEFFICIENTS = clamped_cosine_legendre(FOURIER_ORDER)
_HERMITE = np.polynomial.hermite.hermgauss(HERMITE_NODES)

#: Number of columns of :func:`sphere_basis` before the saturate column.
LEGENDRE_TERMS = _LEGENDRE_ORDERS.size


def sphere_lobe_mass(k: np.ndarray) -> np.ndarray:
    """Int over the sphere of one unit-weight 2-D Gaussian lobe: 1 - e^{-2k}."""
    return -np.expm1(-2.0 * k)


def sphere_first_moment(k: np.ndarray) -> np.ndarray:
    """coth(k) - 1/k: the mean of N.N_Q under the lobe, so D = this * saturate(N.L) far from the terminator."""
    return 1.0 / np.tanh(k) - 1.0 / k


def sphere_series_coefficients(k: np.ndarray) -> np.ndarray:
    """Coefficients of one lobe on :func:`sphere_basis`, shape (..., LEGENDRE_TERMS + 1).

    Lobes with k < SERIES_LIMIT get their Legendre series, the others only their first moment on
    the saturate column (their terminator window comes from :func:`sphere_window_lobes`).
    """
    k = np.asarray(k, dtype=np.float64)
    small = k < SERIES_LIMIT
    coefficients = np.zeros(k.shape + (LEGENDRE_TERMS + 1,))
    coefficients[small, :-1] = bessel_ratios(k[small], FOURIER_ORDER, 0.5)[:, _LEGENDRE_ORDERS] * _LEGENDRE_COEFFICIENTS
    coefficients[~small, -1] = sphere_first_moment(k[~small])
    return coefficients


def sphere_basis(mu: np.ndarray) -> np.ndarray:
    """P_l(mu) for the kept orders l, then saturate(mu): shape (..., LEGENDRE_TERMS + 1)."""
    table = legendre_table(mu, FOURIER_ORDER)[..., _LEGENDRE_ORDERS]
    return np.concatenate([table, np.maximum(mu, 0.0)[..., None]], axis=-1)


def sphere_window_lobes(k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ring lobes whose weighted sum is a sphere lobe of concentration k (meant for k >= SERIES_LIMIT).

    Returns
    -------
    ring_k, ring_weight : ndarray, shape (..., HERMITE_NODES)
        Concentrations k cos(psi_q) and weights such that
        D_sphere(theta, k) = sum_q ring_weight_q D_ring(theta, ring_k_q).
    """
    k = np.asarray(k, dtype=np.float64)[..., None]
    nodes, weights = _HERMITE
    psi = 2.0 * np.arcsin(np.minimum(nodes / np.sqrt(2.0 * k), 1.0))
    ring_k = k * np.cos(psi)
    jacobian = np.sqrt(2.0 / k) / np.sqrt(1.0 - nodes * nodes / (2.0 * k))
    ring_weight = (k / sphere_lobe_mass(k)) * jacobian * weights * np.cos(psi) ** 2 * i0e(ring_k)
    return ring_k, ring_weight
