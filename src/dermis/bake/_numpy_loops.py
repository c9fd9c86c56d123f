"""NumPy versions of the bakers' Numba loops, for jobs too small to repay starting Numba.

Loading Numba and its compiled kernels costs about half a second per process, while the whole
256 x 256 pre-integrated bake takes a few milliseconds; a command-line bake of that size would
spend 99% of its time starting the compiler. Each function here computes what the Numba kernel
of the same name computes, with whole-array operations in the same order of arithmetic, and
:func:`dermis._jit.jit` calls it instead of the kernel when the job's work is at most
:data:`dermis._jit.SMALL_WORK` (a choice made from the sizes of the arguments alone, so a given
bake always takes the same path). The results agree with the kernels' to rounding (the
exponential comes from NumPy instead of the C library), which the tests check against the
kernels themselves.
"""

from __future__ import annotations

import numpy as np
from scipy.special import erf


# ------------------------------------------------------------ dermis.bake._quadrature_series
def bessel_ratio_table_work(k, count, order_offset, headroom) -> int:
    """Loop iterations of :func:`dermis.bake._quadrature_series._bessel_ratio_table`."""
    return k.size * (count + headroom)


def bessel_ratio_table(k, count, order_offset, headroom):
    """Backward recurrence for I_{n+nu}(k) / I_nu(k), n = 0..count, shape (count + 1, k.size)."""
    inverse = 2.0 / np.maximum(k, 1e-300)
    ratio = np.zeros(k.size)
    table = np.empty((count + 1, k.size))
    for n in range(count + headroom, 0, -1):
        ratio = 1.0 / ((n + order_offset) * inverse + ratio)
        if n <= count:
            table[n] = ratio
    table[0] = 1.0
    return np.cumprod(table, axis=0, out=table)


# ---------------------------------------------------------------------- dermis.bake._ring
def accumulate_windows_work(out, mu, b_half_sine, lobe_row, lobe_lo, lobe_hi, constants, lobe_weight) -> int:
    """Texel visits times constants of :func:`dermis.bake._ring.accumulate_windows`."""
    return int(np.maximum(lobe_hi - lobe_lo, 0).sum()) * constants.shape[1]


def accumulate_windows(out, mu, b_half_sine, lobe_row, lobe_lo, lobe_hi, constants, lobe_weight) -> None:
    """Add each lobe's terminator-window correction to ``out`` (R, 3, w), as the Numba kernel does.

    Every (lobe, texel) pair of the windows is evaluated at once; the corrections are added in
    lobe order, like the kernel's loop.
    """
    lengths = np.maximum(lobe_hi - lobe_lo, 0)
    pairs = int(lengths.sum())
    if pairs == 0:
        return
    lobe = np.repeat(np.arange(lengths.size), lengths)
    first = np.cumsum(lengths) - lengths
    texel = lobe_lo[lobe] + (np.arange(pairs) - first[lobe])
    terms = constants.shape[1] - 6

    def column(j):
        return constants[lobe, j]

    s = column(0) * b_half_sine[texel]
    s2 = s * s
    gauss = np.exp(-s2)
    horner = column(5 + terms)
    for j in range(terms - 1, 0, -1):
        horner = horner * s2 + column(5 + j)
    total = column(5) * (0.5 * np.sqrt(np.pi)) * erf(s) - gauss * s * horner
    cosine = mu[texel]
    lit = cosine * (column(2) + column(3) * total)
    lit += np.sqrt(np.maximum(1.0 - cosine * cosine, 0.0)) * gauss * column(4)
    correction = lit - column(1) * np.maximum(cosine, 0.0)
    row = lobe_row[lobe]
    for channel in range(3):
        np.add.at(out, (row, channel, texel), lobe_weight[lobe, channel] * correction)


# ------------------------------------------------------------- dermis.bake.preintegrated
def finish_rows_work(positive, odd_slope, mu, out) -> int:
    """Texels written by :func:`dermis.bake.preintegrated._finish_rows`."""
    return out.size


def finish_rows(positive, odd_slope, mu, out) -> None:
    """Mirror the N.L >= 0 half (r, 3, m) into full rows ``out`` (r, w, 3), clamp, running maximum."""
    width = out.shape[1]
    half = width // 2
    kept = width - half
    low = width - 2 * half
    mirrored = positive[:, :, low:kept] - odd_slope[:, :, None] * mu[low:kept]
    rows = np.concatenate([mirrored[:, :, ::-1], positive[:, :, :kept]], axis=2)
    np.clip(rows, 0.0, 1.0, out=rows)
    np.maximum.accumulate(rows, axis=2, out=rows)
    out[...] = rows.transpose(0, 2, 1)
