"""The few special functions the Gaussian-sum bakers need, in NumPy (no SciPy import).

``scipy.special`` takes about a tenth of a second to import, more than a whole 256 x 256 bake;
the fast paths need only the exponentially scaled modified Bessel functions I0e and I1e, the
error function and log-gamma, which are short enough to evaluate here to about 1e-15 relative.

* I_nu(x) e^-x for nu = 0, 1: the power series I_nu(x) = (x/2)^nu sum_m (x^2/4)^m / (m! (m+nu)!)
  (Abramowitz & Stegun 9.6.10) below :data:`SERIES_BELOW`, where all its terms are positive and
  48 of them reach float64 precision; above, the asymptotic expansion
  I_nu(x) ~ e^x / sqrt(2 pi x) sum_k (-1)^k a_k(nu) / x^k,
  a_k(nu) = prod_{j=1..k} (4 nu^2 - (2j - 1)^2) / (k! 8^k) (A&S 9.7.1), whose smallest term at
  x >= 20 is below 1e-17 of the sum.
* erf and log-gamma: the C library's, through :mod:`math`, element by element (the bakers call
  them on small arrays only).

References
----------
.. [1] Abramowitz, M., Stegun, I. A. (1964). Handbook of Mathematical Functions. Eq. 9.6.10 and
   9.7.1.
"""

from __future__ import annotations

import math

import numpy as np

#: Below this x the power series is used, above it the asymptotic expansion.
SERIES_BELOW = 20.0

#: Terms of the power series: at x = 20 the 48th is 1e-30 of the sum.
_SERIES_TERMS = 48

#: Terms of the asymptotic expansion: at x = 20 the last is below 1e-17 of the sum.
_ASYMPTOTIC_TERMS = 24


def _series_coefficients(order: int) -> np.ndarray:
    """1 / (m! (m + order)!) for m = 0.._SERIES_TERMS, highest first (for Horner's rule)."""
    return np.array([1.0 / (math.factorial(m) * math.factorial(m + order)) for m in range(_SERIES_TERMS)])[::-1]


def _asymptotic_coefficients(order: int) -> np.ndarray:
    """(-1)^k a_k(order) for k = 0.._ASYMPTOTIC_TERMS - 1, highest first."""
    coefficients = [1.0]
    for k in range(1, _ASYMPTOTIC_TERMS):
        coefficients.append(-coefficients[-1] * (4.0 * order * order - (2 * k - 1) ** 2) / (8.0 * k))
    return np.array(coefficients)[::-1]


_SERIES = {order: _series_coefficients(order) for order in (0, 1)}
_ASYMPTOTIC = {order: _asymptotic_coefficients(order) for order in (0, 1)}


def _horner(coefficients: np.ndarray, t: np.ndarray) -> np.ndarray:
    total = np.full_like(t, coefficients[0])
    for c in coefficients[1:]:
        total = total * t + c
    return total


def _scaled_bessel(order: int, x) -> np.ndarray:
    """e^-|x| I_order(x): I_0 is even and I_1 odd; NaN gives NaN and infinity 0, as in SciPy."""
    x = np.asarray(x, dtype=np.float64)
    sign = np.sign(x) if order % 2 else 1.0
    flat = np.abs(x).reshape(-1)
    out = np.empty_like(flat)
    small = flat < SERIES_BELOW
    xs = flat[small]
    out[small] = (0.5 * xs) ** order * _horner(_SERIES[order], 0.25 * xs * xs) * np.exp(-xs)
    xl = flat[~small]
    with np.errstate(divide="ignore", invalid="ignore"):
        out[~small] = _horner(_ASYMPTOTIC[order], 1.0 / xl) / np.sqrt(2.0 * np.pi * xl)
    return sign * out.reshape(x.shape)


def i0e(x) -> np.ndarray:
    """e^-|x| I_0(x), elementwise (like ``scipy.special.i0e``)."""
    return _scaled_bessel(0, x)


def i1e(x) -> np.ndarray:
    """e^-|x| I_1(x), elementwise (like ``scipy.special.i1e``)."""
    return _scaled_bessel(1, x)


def erf(x) -> np.ndarray:
    """The error function, elementwise."""
    return np.vectorize(math.erf, otypes=[np.float64])(x)


def gammaln(x) -> np.ndarray:
    """log |Gamma(x)|, elementwise."""
    return np.vectorize(math.lgamma, otypes=[np.float64])(x)
