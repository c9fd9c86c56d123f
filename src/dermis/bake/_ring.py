"""Penner's ring integral: a quadrature for any profile and a closed-form path for Gaussian sums.

For a ring (cylinder cross-section) of radius r lit at angle theta from its normal,

    D(theta) = Int sat(cos(theta + x)) K(2 r sin(|x| / 2)) dx / Int K(2 r sin(|x| / 2)) dx,

with K the line-integrated profile.

Any profile (:func:`ring_general`). The lit set is the interval [a, b] = [-pi/2 - theta,
pi/2 - theta] (mod 2 pi) and cos(theta + x) = cos(theta) cos(x) - sin(theta) sin(x), so

    D = (cos(theta) Int_a^b K cos x dx - sin(theta) Int_a^b K sin x dx) / Int K dx.

The three indefinite integrals depend on r only; they are sampled once per radius on panels graded
towards x = 0 (Burley's line-integrated kernel has a log singularity there), interpolated in
Chebyshev points and read back at every texel's interval ends (:func:`_ring_moments`, the scheme
of :class:`ChebyshevCumulative` in one pass): about 1e-12 from adaptive quadrature. K itself,
often costly (Bessel functions, or a quadrature per chord), is evaluated only once per call, on
panels graded towards chord 0, and its Chebyshev interpolant is read at every radius's nodes.

Gaussian sums. One 1-D Gaussian of variance v seen round a ring of radius r is, in x,
exp(k (cos x - 1)) with k = r^2 / v: a von Mises density with normaliser 2 pi e^{-k} I_0(k). Its
convolution with saturate(cos) has the Fourier series sum_n c_n (I_n(k) / I_0(k)) cos(n theta),
exact and cheap while k < SERIES_LIMIT (:func:`ring_series_coefficients`, :func:`ring_basis`).
For larger k the lobe is narrow: away from the terminator it returns A1 saturate(N.L) with
A1 = I_1/I_0 (to 3e-16), and within |S| < WINDOW_S of it, S = sqrt(2k) sin(b/2),
b = pi/2 - theta, the substitution s = sqrt(2k) sin(x/2) turns

    Int_0^b e^{k (cos x - 1)} cos x dx = sqrt(2/k) Int_0^S e^{-s^2} (1 - 2u) (1 - u)^(-1/2) ds,

u = s^2 / 2k, into incomplete Gaussian moments (erf and e^{-S^2} S^(2m-1)) times the binomial
series of (1 - 2u)(1 - u)^(-1/2), truncated after ASYMPTOTIC_TERMS terms. The error is about
(2M + 1)!! / (2 (2k)^(M+1)): 3e-11 at k = 32, below 1e-15 at k = SERIES_LIMIT (both checked
against adaptive quadrature). The sine moment is exact, (e^{k(cos a - 1)} - e^{k(cos b - 1)}) / k;
the far end a contributes e^{-k} and is dropped. :func:`accumulate_windows` adds these window
corrections, D_lobe - A1 saturate(N.L), in a Numba loop.

References
----------
.. [1] Penner, E., Borshukov, G. (2011). Pre-integrated skin shading. GPU Pro 2. Eq. 1.
.. [2] Mardia, K. V., Jupp, P. E. (2000). Directional Statistics. Wiley. The von Mises density and
   its trigonometric moments I_n(k)/I_0(k), sec. 3.5.4.
.. [3] Abramowitz, M., Stegun, I. A. (1964). Handbook of Mathematical Functions. Incomplete
   Gaussian moments by the recurrence of 6.5.22 (lower incomplete gamma), binomial series 3.6.9.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import i0e, i1e

from dermis._jit import jit
from dermis.bake import _numpy_loops
from dermis.bake._quadrature import (
    ChebyshevCumulative,
    chebyshev_matrices,
    graded_breaks,
)
from dermis.bake._quadrature_series import bessel_ratios, clamped_cosine_fourier

#: Smallest panel of the kernel's interpolant in chord, as a fraction of the support: below
#: 1e-15 mm for any support under a metre, where a log-singular kernel's share is negligible.
_KERNEL_SMALLEST = 1e-18


#: Chebyshev points per panel of the cumulative integrals in x.
_ORDER = 16

#: Panels in x of every radius, as fractions of its angular support.
_PATTERN = graded_breaks(1.0)


def _angular_support(support_mm: float, radius_mm: np.ndarray, limit: float) -> np.ndarray:
    """Largest |x| (radians, <= limit) at which the kernel can be non-negligible, per radius."""
    half_chord = support_mm / (2.0 * np.asarray(radius_mm, dtype=np.float64))
    return np.where(half_chord >= 1.0, limit, np.minimum(limit, 2.0 * np.arcsin(np.minimum(half_chord, 1.0))))


def ring_general(kernel, support_mm: float, radius_mm: np.ndarray, theta: np.ndarray, half_range: float = np.pi):
    """D on a ring at several radii, any kernel.

    Parameters
    ----------
    kernel : callable
        ``kernel(chord)`` -> (..., 3): the line-integrated profile at chord lengths in mm.
    support_mm : float
        Chord beyond which the kernel is negligible (mm).
    radius_mm : ndarray, shape (R,)
        Ring radii r in mm.
    theta : ndarray, shape (m,)
        Angles between the normal and the light, radians in [0, pi].
    half_range : float
        The ring is integrated over [-half_range, half_range]: pi for the full circle, pi/2 for the
        range printed in Penner & Borshukov (2011).

    Returns
    -------
    values : ndarray, shape (R, m, 3), float64
        D at each radius and theta.
    first_moment : ndarray, shape (R, 3)
        Int K cos x dx / Int K dx, so that D(pi - theta) = D(theta) - first_moment cos(theta).
    """
    radius_mm = np.asarray(radius_mm, dtype=np.float64)
    x_max = _angular_support(support_mm, radius_mm, half_range)
    # No chord exceeds the support; the kernel is sampled once on graded panels in chord and read
    # back at every radius's nodes, instead of being evaluated R times over.
    kernel_table = ChebyshevCumulative(kernel, graded_breaks(support_mm, smallest=_KERNEL_SMALLEST))

    b = 0.5 * np.pi - theta
    a = -0.5 * np.pi - theta
    if half_range < np.pi:
        # Only [-half_range, b] of the lit interval lies on the integrated arc.
        a = np.full_like(theta, -half_range)
    wraps = a < -np.pi
    ends = np.stack([b, np.where(wraps, a + 2.0 * np.pi, a)])  # (2, m)
    # Visited in increasing |end|, the same order at every radius (ends scale by 1 / x_max).
    flat_ends = np.abs(ends).reshape(-1)
    order = np.argsort(flat_ends, kind="stable")
    points, _, matrix = chebyshev_matrices(_ORDER)
    sorted_at, total = _ring_moments(
        kernel_table.interpolant[0],
        kernel_table.breaks,
        radius_mm,
        x_max,
        _PATTERN,
        points,
        matrix,
        np.ascontiguousarray(flat_ends[order]),
    )
    moments_at = np.empty_like(sorted_at)
    moments_at[:, order] = sorted_at
    moments_at = moments_at.reshape((radius_mm.size,) + ends.shape + (9,))  # (R, 2, m, 9)
    cos_at = np.sign(ends)[..., None] * moments_at[..., 0:3]  # Int_0^y K cos is odd in y
    sin_at = moments_at[..., 3:6]  # Int_0^y K sin is even in y
    cos_part = cos_at[:, 0] - cos_at[:, 1] + wraps[:, None] * (2.0 * total[:, None, 0:3])
    sin_part = sin_at[:, 0] - sin_at[:, 1]
    lit = np.cos(theta)[:, None] * cos_part - np.sin(theta)[:, None] * sin_part
    return lit / (2.0 * total[:, None, 6:9]), total[:, 0:3] / total[:, 6:9]


@jit(nogil=True)
def _ring_moments(kernel_series, kernel_breaks, radius, x_max, pattern, points, matrix, ends):
    """Int_0^y (K cos x, K sin x, K) dx at the sorted ends y (q,) for every radius, and the totals.

    Row r's integrand is sampled at the Chebyshev points of the panels pattern * x_max[r], with
    K(2 r sin(x/2)) read from the kernel's Chebyshev series (``kernel_series`` (P', n', 3) on
    ``kernel_breaks``). The cumulative integral of the interpolant at t in a panel is
    sum_j L_j(t) g_j times the half-width, with L = matrix^T T(t) (``matrix`` maps samples to the
    antiderivative's Chebyshev coefficients, as in :class:`ChebyshevCumulative`), plus the earlier
    panels' totals (L at t = 1: the column sums of ``matrix``). L depends on the end and x_max
    only, so rows that share x_max share it.

    Returns
    -------
    at : ndarray, shape (R, q, 9)
        Cumulative integrals (K cos x, K sin x, K per channel) at each end (clamped to x_max).
    total : ndarray, shape (R, 9)
        The same over [0, x_max].
    """
    rows, count, panels, order = radius.size, ends.size, pattern.size - 1, points.size
    kernel_panels, kernel_terms = kernel_breaks.size - 1, kernel_series.shape[1]
    weights = np.zeros(order)
    for i in range(order + 1):
        for j in range(order):
            weights[j] += matrix[i, j]
    at = np.empty((rows, count, 9))
    total = np.empty((rows, 9))
    samples = np.empty((9, order))  # functions first: the dot products below run along j
    lagrange = np.empty((count, order))
    chebyshev = np.empty(max(order + 1, kernel_terms))
    running = np.empty(9)
    node_half_sine = np.empty((panels, order))
    node_cos = np.empty((panels, order))
    node_sin = np.empty((panels, order))
    for r in range(rows):
        scale = x_max[r]
        fresh = r == 0 or scale != x_max[r - 1]
        if fresh:
            for p in range(panels):
                for j in range(order):
                    x = scale * (0.5 * (pattern[p] + pattern[p + 1]) + 0.5 * (pattern[p + 1] - pattern[p]) * points[j])
                    node_half_sine[p, j], node_cos[p, j], node_sin[p, j] = math.sin(0.5 * x), math.cos(x), math.sin(x)
        running[:] = 0.0
        q = 0
        for p in range(panels):
            middle = 0.5 * (pattern[p] + pattern[p + 1])
            half = 0.5 * (pattern[p + 1] - pattern[p])
            for j in range(order):
                chord = min(max(2.0 * radius[r] * node_half_sine[p, j], kernel_breaks[0]), kernel_breaks[-1])
                k = min(max(np.searchsorted(kernel_breaks, chord, side="right") - 1, 0), kernel_panels - 1)
                t = (chord - 0.5 * (kernel_breaks[k] + kernel_breaks[k + 1])) / (
                    0.5 * (kernel_breaks[k + 1] - kernel_breaks[k])
                )
                t = min(max(t, -1.0), 1.0)
                chebyshev[0], chebyshev[1] = 1.0, t
                for i in range(2, kernel_terms):
                    chebyshev[i] = 2.0 * t * chebyshev[i - 1] - chebyshev[i - 2]
                k0 = k1 = k2 = 0.0
                for i in range(kernel_terms):
                    k0 += kernel_series[k, i, 0] * chebyshev[i]
                    k1 += kernel_series[k, i, 1] * chebyshev[i]
                    k2 += kernel_series[k, i, 2] * chebyshev[i]
                cos_x, sin_x = node_cos[p, j], node_sin[p, j]
                samples[0, j], samples[1, j], samples[2, j] = k0 * cos_x, k1 * cos_x, k2 * cos_x
                samples[3, j], samples[4, j], samples[5, j] = k0 * sin_x, k1 * sin_x, k2 * sin_x
                samples[6, j], samples[7, j], samples[8, j] = k0, k1, k2
            width = half * scale
            while q < count and (ends[q] / scale < pattern[p + 1] or p == panels - 1):
                if fresh:
                    t = min(max((min(ends[q] / scale, 1.0) - middle) / half, -1.0), 1.0)
                    chebyshev[0], chebyshev[1] = 1.0, t
                    for i in range(2, order + 1):
                        chebyshev[i] = 2.0 * t * chebyshev[i - 1] - chebyshev[i - 2]
                    for j in range(order):
                        value = 0.0
                        for i in range(order + 1):
                            value += matrix[i, j] * chebyshev[i]
                        lagrange[q, j] = value
                for f in range(9):
                    value = 0.0
                    for j in range(order):
                        value += lagrange[q, j] * samples[f, j]
                    at[r, q, f] = running[f] + width * value
                q += 1
            for f in range(9):
                value = 0.0
                for j in range(order):
                    value += weights[j] * samples[f, j]
                running[f] += width * value
        total[r] = running
    return at, total


# ----------------------------------------------------------------------------- Gaussian sums

#: Concentration k = r^2 / v at which a lobe switches from the Fourier series to the window.
SERIES_LIMIT = 256.0

#: Highest Fourier order kept; the truncation error at k = SERIES_LIMIT is below 1e-14.
FOURIER_ORDER = 128

#: Half-width of the terminator window in S = sqrt(2k) sin(b/2): outside, e^{-S^2} < 3e-16.
WINDOW_S = 6.0

#: Terms of the binomial series in the window.
ASYMPTOTIC_TERMS = 6


def _binomial_series(terms: int) -> np.ndarray:
    """Coefficients g_m of (1 - 2u)(1 - u)^(-1/2) = sum_m g_m u^m, shape (terms + 1,)."""
    e = np.ones(terms + 1)
    for m in range(1, terms + 1):
        e[m] = e[m - 1] * (2 * m - 1) / (2 * m)
    g = e.copy()
    g[1:] -= 2.0 * e[:-1]
    return g


_SERIES = _binomial_series(ASYMPTOTIC_TERMS)
_FOURIER_ORDERS, _FOURIER_COEFFICIENTS = clamped_cosine_fourier(FOURIER_ORDER)

#: Number of columns of :func:`ring_basis` before the saturate column.
FOURIER_TERMS = _FOURIER_ORDERS.size


def ring_lobe_mass(k: np.ndarray, variances: np.ndarray) -> np.ndarray:
    """Int over the circle of one unit-weight 1-D Gaussian lobe, up to a common factor: I0e(k)/sqrt(v)."""
    return i0e(k) / np.sqrt(variances)


def first_moment(k: np.ndarray) -> np.ndarray:
    """I_1(k) / I_0(k): what a von Mises lobe leaves of cos, i.e. D = A1 saturate(N.L) far from the terminator."""
    return i1e(k) / i0e(k)


def ring_series_coefficients(k: np.ndarray) -> np.ndarray:
    """Coefficients of one lobe on :func:`ring_basis`, shape (..., FOURIER_TERMS + 1).

    Lobes with k < SERIES_LIMIT get their Fourier series; the others only A1 on the saturate
    column (their terminator window is added by :func:`accumulate_windows`).
    """
    k = np.asarray(k, dtype=np.float64)
    small = k < SERIES_LIMIT
    coefficients = np.zeros(k.shape + (FOURIER_TERMS + 1,))
    coefficients[small, :-1] = bessel_ratios(k[small], FOURIER_ORDER, 0.0)[:, _FOURIER_ORDERS] * _FOURIER_COEFFICIENTS
    coefficients[~small, -1] = first_moment(k[~small])
    return coefficients


def ring_basis(mu: np.ndarray) -> np.ndarray:
    """cos(n theta) for the kept orders n, then saturate(mu): shape (..., FOURIER_TERMS + 1)."""
    theta = np.arccos(np.clip(mu, -1.0, 1.0))
    return np.concatenate([np.cos(theta[..., None] * _FOURIER_ORDERS), np.maximum(mu, 0.0)[..., None]], axis=-1)


def window_half_sine(k: np.ndarray) -> np.ndarray:
    """Largest |sin(b/2)| inside the terminator window of a lobe of concentration k."""
    return WINDOW_S / np.sqrt(2.0 * k)


def _moment_recurrence(terms: int) -> tuple[np.ndarray, np.ndarray]:
    """J_m(S) = Int_0^S e^{-s^2} s^{2m} ds = c_m J_0(S) - e^{-S^2} sum_{j=1}^{m} d_{m,j} S^{2j-1}.

    From J_m = (m - 1/2) J_{m-1} - S^{2m-1} e^{-S^2} / 2. Returns c (terms + 1,) and
    d (terms + 1, terms + 1) with d[m, j] for 1 <= j <= m.
    """
    c = np.ones(terms + 1)
    d = np.zeros((terms + 1, terms + 1))
    for m in range(1, terms + 1):
        c[m] = (m - 0.5) * c[m - 1]
        d[m, :m] = (m - 0.5) * d[m - 1, :m]
        d[m, m] = 0.5
    return c, d


_MOMENT_C, _MOMENT_D = _moment_recurrence(ASYMPTOTIC_TERMS)


def lobe_constants(lobe_k: np.ndarray) -> np.ndarray:
    """Per-lobe constants of :func:`accumulate_windows`, shape (p, 5 + ASYMPTOTIC_TERMS).

    Columns: sqrt(2k); A1; A1 / 2; 2 / (sqrt(2k) N); 1 / (k N) with N = 2 pi I0e(k) the lobe's
    total; alpha = sum_m g_m c_m (2k)^-m; beta_j = sum_{m >= j} g_m d_{m,j} (2k)^-m, j = 1..M, so
    that sum_m g_m J_m(S) / (2k)^m = alpha J_0(S) - e^{-S^2} S sum_j beta_j S^{2(j-1)}.
    """
    lobe_k = np.asarray(lobe_k, dtype=np.float64)
    powers = (0.5 / lobe_k)[:, None] ** np.arange(ASYMPTOTIC_TERMS + 1)  # (p, M + 1)
    root = np.sqrt(2.0 * lobe_k)
    norm = 2.0 * np.pi * i0e(lobe_k)
    a1 = first_moment(lobe_k)
    alpha = powers @ (_SERIES * _MOMENT_C)
    beta = (powers * _SERIES) @ _MOMENT_D[:, 1:]  # (p, M)
    columns = [root, a1, 0.5 * a1, 2.0 / (root * norm), 1.0 / (lobe_k * norm), alpha]
    return np.concatenate([np.stack(columns, axis=-1), beta], axis=-1)


@jit(numpy_version=_numpy_loops.accumulate_windows, work=_numpy_loops.accumulate_windows_work, nogil=True)
def accumulate_windows(out, mu, b_half_sine, lobe_row, lobe_lo, lobe_hi, constants, lobe_weight):
    """Add each lobe's terminator-window correction D_lobe - A1 saturate(mu), times its weight.

    Parameters
    ----------
    out : ndarray, shape (R, 3, w), float64
        Accumulator; lobe p adds to out[lobe_row[p], :, i] for i in [lobe_lo[p], lobe_hi[p]).
    mu, b_half_sine : ndarray, shape (w,)
        N.L of each texel and sin(b/2) with b = asin(N.L).
    lobe_row, lobe_lo, lobe_hi : ndarray of int64, shape (p,)
        Row and half-open texel range of each lobe's window.
    constants : ndarray, shape (p, 5 + ASYMPTOTIC_TERMS)
        :func:`lobe_constants` of the lobes.
    lobe_weight : ndarray, shape (p, 3)
        Normalised weight of each lobe per channel.
    """
    half_root_pi = 0.5 * np.sqrt(np.pi)
    terms = constants.shape[1] - 6
    for p in range(lobe_row.size):
        root, a1, half_a1 = constants[p, 0], constants[p, 1], constants[p, 2]
        cos_scale, sin_scale, alpha = constants[p, 3], constants[p, 4], constants[p, 5]
        row = lobe_row[p]
        w0, w1, w2 = lobe_weight[p, 0], lobe_weight[p, 1], lobe_weight[p, 2]
        for i in range(lobe_lo[p], lobe_hi[p]):
            s = root * b_half_sine[i]
            s2 = s * s
            gauss = math.exp(-s2)
            horner = constants[p, 5 + terms]
            for j in range(terms - 1, 0, -1):
                horner = horner * s2 + constants[p, 5 + j]
            total = alpha * half_root_pi * math.erf(s) - gauss * s * horner
            cosine = mu[i]
            lit = cosine * (half_a1 + cos_scale * total)
            lit += math.sqrt(max(1.0 - cosine * cosine, 0.0)) * gauss * sin_scale
            correction = lit - a1 * max(cosine, 0.0)
            out[row, 0, i] += w0 * correction
            out[row, 1, i] += w1 * correction
            out[row, 2, i] += w2 * correction
