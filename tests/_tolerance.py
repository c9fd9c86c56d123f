"""How close is close enough: the numerical tolerance policy of the dermis test suite.

A tolerance in this suite states the size of the error the computation is allowed to make, so that
it holds on every machine and still fails for a real bug. NumPy and SciPy reach different machine
code on different CPUs: OpenBLAS picks its matrix and dot kernels at run time (Haswell, SkylakeX,
Cooperlake, SapphireRapids, Zen... each with its own blocking, vector width and FMA use), NumPy's
ufuncs dispatch to SSE, AVX2 or AVX-512 loops, and Numba compiles dermis's kernels for the host
CPU (and small inputs run their NumPy version instead, see ``dermis._jit``). Each path rounds
correctly per operation or nearly so, but sums come out in a different order, so the last bits
differ. ``tests/conftest.py`` says how to reproduce another machine's paths. A tolerance that only
holds for one kernel's rounding (``atol=1e-14`` on a sum of 8192 texels) is a flaky test.

The rules
---------
1. **Float64 sums with cancellation** (quadratures, projections, dot and matrix products, any sum
   whose result is much smaller than its terms): an absolute tolerance scaled to the magnitude of
   the terms, :func:`sum_atol` / :func:`assert_sum_close`::

       atol = SUM_SAFETY * sqrt(n) * eps64 * sum_i |t_i|

   Why this size. Any summation order gives |S_computed - S| <= gamma_(n-1) sum |t_i| with
   gamma_k = k u / (1 - k u), u = eps64 / 2 (Higham, N. J. (2002). Accuracy and Stability of
   Numerical Algorithms, 2nd ed., SIAM, section 4.2, eq. 4.4); a dot product adds one rounding per
   product (section 3.1). That worst case (n u) assumes every rounding error has the same sign.
   Modelling the rounding errors as independent, mean zero and bounded by u gives
   |S_computed - S| <= lambda sqrt(n) u sum |t_i| (to first order) except with probability at
   most 2 n exp(-lambda^2 / 2) (Higham, N. J., Mary, T. (2019). A new approach to probabilistic
   rounding error analysis. SIAM J. Sci. Comput. 41(5), A2815-A2835, theorem 3.1). Two
   computations are compared (the tested one and the expected value, or two BLAS kernels), each
   allowed lambda = 8: together 16 sqrt(n) u = 8 sqrt(n) eps64, exceeded by chance with probability
   below 3e-14 n per sum. Terms that are all equal are the known exception (their errors add up
   with one sign under recursive summation); NumPy's pairwise sum and BLAS's blocked sums keep
   even those far below this bound for the sizes used here.
   Scale: a constant environment projected onto band 1 over 64 x 128 texels has sum |t| = 3.1
   (the integral of |Y_1m| over the sphere), so atol = 5e-13; the observed kernel-to-kernel
   difference is 1.4e-14, while any real bug (a wrong texel weight, a swapped axis, a missing
   weight correction) moves the result by 1e-6 or more.
2. **Float64 values that are not long sums** (closed forms, a few dozen operations, an independent
   formula for the same quantity): :func:`assert_float64_close` with a stated number of ulps,
   |a - e| <= ulps * eps64 * max(|e|, scale). ``scale`` is the magnitude of the quantities that
   cancelled (by default the largest |e| of the array), so values near zero are judged at the
   scale of the data and not with a relative tolerance that no rounding can meet.
3. **Float32 results** (frames rendered on the GPU, float32 textures, shader constants):
   :func:`assert_float32_close`, the same rule with eps32 = 1.19e-7: float32 rounding scaled by
   the magnitude of the values. Two shader programs evaluating the same expression, or one
   program on two drivers, may contract a * b + c into an FMA or not, reorder a sum, or use
   approximate exp, pow and division (Kessenich, J. et al. (2017). The OpenGL Shading Language,
   version 4.60, section 4.7.1: 2.5 ulp for division, 3 + 2 |x| ulp for exp, pow inherited from
   exp2 and log2), so frames from two programs are never compared bit for bit.
4. **Exact equality** only where the result is exact by construction: bits written to a file
   and read back, integer counts, the same code path run twice on the same input (determinism),
   values set exactly (zero where no light arrives, the identity kernel), and IEEE-exact
   arithmetic (small integers, powers of two). Never between two code paths (two BLAS kernels,
   two SIMD loops, two shader programs, a vectorised and a scalar version).
5. **pytest.approx** adds ``abs=1e-12`` unless told otherwise, so ``approx(x, rel=1e-14)`` means
   "within 1e-12" for |x| < 100. Give ``abs=`` whenever ``rel * |x|`` could be below 1e-12, or use
   the helpers here (``tests/test_tolerance.py`` checks the suite for rel without abs).
6. **Discretisation is not rounding.** The error of a quadrature rule, an interpolant or a Monte
   Carlo estimate has its own size (O(1/H^2), the quad error estimate, k sigma); such tolerances
   say next to the assertion where their size comes from.

The helpers raise ``AssertionError`` with the largest error, the tolerance and the rule used.
"""

from __future__ import annotations

import numpy as np

#: Float64 machine epsilon, 2.22e-16 (the gap between 1 and the next double).
EPS64 = float(np.finfo(np.float64).eps)
#: Float32 machine epsilon, 1.19e-7.
EPS32 = float(np.finfo(np.float32).eps)
#: lambda of the probabilistic bound for each of the two compared sums (see rule 1): 8 sqrt(n) eps64.
SUM_SAFETY = 8.0


def sum_atol(terms, axis=None):
    """Absolute tolerance for a float64 sum of ``terms`` over ``axis`` (rule 1).

    Parameters
    ----------
    terms : array_like
        The terms as they enter the sum (for a dot product, the products), any shape.
    axis : int or tuple of int, optional
        The axes summed over; all of them by default.

    Returns
    -------
    float or ndarray
        ``SUM_SAFETY * sqrt(n) * eps64 * sum(|terms|, axis)``, shape of the sum.

    Examples
    --------
    >>> float(sum_atol([1.0, -1.0, 1e-3])) == 8.0 * np.sqrt(3.0) * EPS64 * 2.001
    True
    """
    terms = np.abs(np.asarray(terms, dtype=np.float64))
    if axis is None:
        count = terms.size
    else:
        axes = (axis,) if np.isscalar(axis) else tuple(axis)
        count = int(np.prod([terms.shape[a] for a in axes]))
    return SUM_SAFETY * np.sqrt(max(count, 1)) * EPS64 * np.sum(terms, axis=axis)


def _check(actual, expected, tolerance, rule):
    actual = np.asarray(actual, dtype=np.float64)
    expected = np.asarray(expected, dtype=np.float64)
    error = np.abs(actual - expected)
    bad = ~(error <= tolerance)  # NaN counts as a failure
    if np.any(bad):
        error, tolerance = np.broadcast_arrays(error, tolerance)
        worst = np.unravel_index(np.argmax(np.where(bad, error / np.maximum(tolerance, 1e-300), 0.0)), error.shape)
        raise AssertionError(
            f"{np.count_nonzero(bad)} of {bad.size} values outside the tolerance ({rule}); worst at index "
            f"{tuple(int(i) for i in worst)}: |actual - expected| = {float(error[worst]):.3e} > "
            f"{float(tolerance[worst]):.3e}"
        )


def assert_sum_close(actual, expected, terms, axis=None):
    """Assert that float64 sums agree to rounding: |actual - expected| <= :func:`sum_atol` (rule 1).

    Parameters
    ----------
    actual, expected : array_like
        The computed sums and the exact (or independently computed) values, broadcastable.
    terms : array_like
        The terms of the sum, whose magnitudes set the tolerance.
    axis : int or tuple of int, optional
        The axes of ``terms`` that were summed; all of them by default.

    Examples
    --------
    >>> terms = np.array([0.1] * 10 + [-1.0])
    >>> assert_sum_close(terms.sum(), 0.0, terms)  # 0.1 ten times is not exactly 1 in binary
    """
    tolerance = sum_atol(terms, axis)
    _check(actual, expected, tolerance, f"float64 sum: {SUM_SAFETY:g} sqrt(n) eps64 sum|terms|")


def _scaled(expected, ulps, eps, scale):
    magnitude = np.abs(np.asarray(expected, dtype=np.float64))
    if scale is None:
        scale = np.max(magnitude, initial=0.0)
    return ulps * eps * np.maximum(magnitude, scale)


def assert_float64_close(actual, expected, *, ulps, scale=None):
    """Assert agreement to ``ulps`` float64 roundings of the data's magnitude (rule 2).

    Parameters
    ----------
    actual, expected : array_like
        Broadcastable float arrays.
    ulps : float
        How many units of eps64 the computation may lose (say why at the call).
    scale : float, optional
        Magnitude below which errors are judged absolutely: the size of the terms that cancelled.
        Default: the largest |expected|.

    Examples
    --------
    >>> assert_float64_close(0.1 + 0.2, 0.3, ulps=2)
    """
    tolerance = _scaled(expected, ulps, EPS64, scale)
    _check(actual, expected, tolerance, f"float64: {ulps:g} eps64 x magnitude")


def assert_float32_close(actual, expected, *, ulps, scale=None):
    """Assert agreement to ``ulps`` float32 roundings of the data's magnitude (rule 3).

    Parameters
    ----------
    actual, expected : array_like
        Broadcastable arrays (float32 results, compared in float64).
    ulps : float
        How many units of eps32 (1.19e-7) the computation may lose (say why at the call).
    scale : float, optional
        Magnitude below which errors are judged absolutely (for a frame: its brightest value).
        Default: the largest |expected|.

    Examples
    --------
    >>> assert_float32_close(np.float32(1.0 / 3.0), 1.0 / 3.0, ulps=1)
    """
    tolerance = _scaled(expected, ulps, EPS32, scale)
    _check(actual, expected, tolerance, f"float32: {ulps:g} eps32 x magnitude")
