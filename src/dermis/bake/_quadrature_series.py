"""Series building blocks of the Gaussian-sum fast paths: Bessel-function ratios and the expansions
of the clamped cosine saturate(cos y).

For one Gaussian lobe of variance v on a ring or sphere of radius r the kernel is a von Mises
(ring) or von Mises-Fisher (sphere) density of concentration k = r^2 / v, and convolving it with
saturate(cos) multiplies each Fourier (ring) or Legendre (sphere) coefficient of saturate(cos) by
a ratio of modified Bessel functions, I_n(k) / I_0(k) or I_{l+1/2}(k) / I_{1/2}(k).

References
----------
.. [1] Mardia, K. V., Jupp, P. E. (2000). Directional Statistics. Wiley. Von Mises
   trigonometric moments I_n(k)/I_0(k) (sec. 3.5.4); von Mises-Fisher on the sphere (sec. 9.3).
.. [2] Abramowitz, M., Stegun, I. A. (1964). Handbook of Mathematical Functions. Recurrence
   I_{nu-1}(z) - I_{nu+1}(z) = (2 nu / z) I_nu(z) (9.6.26), run backwards for the ratios
   (stable in that direction, sec. 9.12 on Miller's algorithm).
.. [3] Basri, R., Jacobs, D. (2003). Lambertian reflectance and linear subspaces. IEEE TPAMI
   25(2). Legendre coefficients of the clamped cosine (eq. 8).
"""

from __future__ import annotations

import numpy as np
from scipy.special import gammaln

from dermis._jit import jit
from dermis.bake import _numpy_loops

#: Extra backward-recurrence steps above the highest order wanted; enough for k <= 64.
_RECURRENCE_HEADROOM = 96


def bessel_ratios(k: np.ndarray, count: int, order_offset: float) -> np.ndarray:
    """I_{n + nu}(k) / I_nu(k) for n = 0..count, with nu = ``order_offset``.

    Parameters
    ----------
    k : ndarray, shape (...)
        Concentrations, > 0 (values below 1e-300 are treated as 1e-300).
    count : int
        Highest n.
    order_offset : float
        nu: 0 for the ring's I_n / I_0, 0.5 for the sphere's I_{l+1/2} / I_{1/2}.

    Returns
    -------
    ndarray, shape (..., count + 1)
        Column 0 is 1.
    """
    k = np.asarray(k, dtype=np.float64)
    table = _bessel_ratio_table(np.ascontiguousarray(k.reshape(-1)), count, float(order_offset), _RECURRENCE_HEADROOM)
    return table.T.reshape(k.shape + (count + 1,))


@jit(numpy_version=_numpy_loops.bessel_ratio_table, work=_numpy_loops.bessel_ratio_table_work, nogil=True)
def _bessel_ratio_table(k, count, order_offset, headroom):
    """Backward recurrence rho_n = I_{n+nu} / I_{n-1+nu} = 1 / (2 (n + nu) / k + rho_{n+1}), then
    running products; shape (count + 1, size), the loops over k innermost so that they vectorise."""
    size = k.size
    inverse = np.empty(size)
    for p in range(size):
        inverse[p] = 2.0 / max(k[p], 1e-300)
    ratio = np.zeros(size)
    table = np.empty((count + 1, size))
    for n in range(count + headroom, 0, -1):
        scale = n + order_offset
        for p in range(size):
            ratio[p] = 1.0 / (scale * inverse[p] + ratio[p])
        if n <= count:
            table[n] = ratio
    table[0] = 1.0
    for n in range(1, count + 1):
        for p in range(size):
            table[n, p] *= table[n - 1, p]
    return table


def clamped_cosine_fourier(count: int) -> tuple[np.ndarray, np.ndarray]:
    """Fourier series saturate(cos y) = sum_n c_n cos(n y), nonzero terms up to n = ``count``.

    Returns
    -------
    orders, coefficients : ndarray, shape (m,)
        n = 0, 1, 2, 4, 6, ... with c_0 = 1/pi, c_1 = 1/2 and, for even n >= 2,
        c_n = 2 (-1)^(n/2 + 1) / (pi (n^2 - 1)).
    """
    even = np.arange(2, count + 1, 2)
    orders = np.concatenate([[0, 1], even])
    coefficients = np.concatenate([[1.0 / np.pi, 0.5], 2.0 * (-1.0) ** (even // 2 + 1) / (np.pi * (even**2 - 1.0))])
    return orders, coefficients


def clamped_cosine_legendre(count: int) -> tuple[np.ndarray, np.ndarray]:
    """Legendre series saturate(mu) = sum_l a_l P_l(mu), nonzero terms up to l = ``count``.

    Returns
    -------
    orders, coefficients : ndarray, shape (m,)
        l = 0, 1, 2, 4, ... with a_0 = 1/4, a_1 = 1/2 and, for even l >= 2,
        a_l = (2l + 1)/2 * (-1)^(l/2 + 1) (l - 2)! / (2^l (l/2 - 1)! (l/2 + 1)!).
    """
    even = np.arange(2, count + 1, 2)
    half = even // 2
    magnitude = np.exp(gammaln(even - 1.0) - even * np.log(2.0) - gammaln(half) - gammaln(half + 2.0))
    orders = np.concatenate([[0, 1], even])
    coefficients = np.concatenate([[0.25, 0.5], 0.5 * (2 * even + 1) * (-1.0) ** (half + 1) * magnitude])
    return orders, coefficients


def legendre_table(mu: np.ndarray, count: int) -> np.ndarray:
    """P_l(mu) for l = 0..count by Bonnet's recurrence, shape (..., count + 1)."""
    mu = np.asarray(mu, dtype=np.float64)
    table = np.empty(mu.shape + (count + 1,))
    table[..., 0] = 1.0
    if count >= 1:
        table[..., 1] = mu
    for l in range(1, count):
        table[..., l + 1] = ((2 * l + 1) * mu * table[..., l] - l * table[..., l - 1]) / (l + 1)
    return table
