"""The NumPy versions of the bakers' Numba loops (dermis.bake._numpy_loops) against the kernels.

Each NumPy function must compute what its Numba kernel computes; the kernels run compiled here
(the placeholder's ``dispatcher`` path), on inputs shaped like the bakers' own.
"""

import numpy as np
import pytest

import dermis._jit as jit
from dermis.bake import _numpy_loops
from dermis.bake._quadrature_series import _bessel_ratio_table
from dermis.bake._ring import SERIES_LIMIT, accumulate_windows, lobe_constants, window_half_sine
from dermis.bake.preintegrated import _finish_rows, bake_preintegrated


def _compiled(placeholder):
    if placeholder.dispatcher is None:
        jit._materialise()
    return placeholder.dispatcher


def test_bessel_ratio_table_matches_the_kernel():
    k = np.geomspace(1e-3, SERIES_LIMIT, 257)
    for offset in (0.0, 0.5):
        expected = _compiled(_bessel_ratio_table)(k, 40, offset, 96)
        np.testing.assert_allclose(_numpy_loops.bessel_ratio_table(k, 40, offset, 96), expected, rtol=1e-14, atol=0)


def test_accumulate_windows_matches_the_kernel():
    rng = np.random.default_rng(7)
    width, rows = 97, 5
    mu = np.sort(rng.uniform(-1.0, 1.0, width))
    sine = np.sin(0.5 * np.arcsin(mu))
    lobe_k = rng.uniform(SERIES_LIMIT, 40 * SERIES_LIMIT, 12)
    half = window_half_sine(lobe_k)
    lo = np.searchsorted(sine, -half)
    hi = np.searchsorted(sine, half)
    row = rng.integers(0, rows, lobe_k.size)
    constants = lobe_constants(lobe_k)
    weight = rng.uniform(0.0, 1.0, (lobe_k.size, 3))
    start = rng.uniform(0.0, 1.0, (rows, 3, width))
    expected, got = start.copy(), start.copy()
    _compiled(accumulate_windows)(expected, mu, sine, row, lo, hi, constants, weight)
    _numpy_loops.accumulate_windows(got, mu, sine, row, lo, hi, constants, weight)
    assert np.any(expected != start)  # the windows do add something
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("width", [1, 2, 7, 16])
def test_finish_rows_matches_the_kernel(width):
    rng = np.random.default_rng(width)
    half = width // 2
    mu = 2.0 * (np.arange(half, width) + 0.5) / width - 1.0
    positive = rng.uniform(-0.2, 1.2, (4, 3, mu.size))
    slope = rng.uniform(0.0, 1.0, (4, 3))
    expected, got = np.empty((4, width, 3)), np.empty((4, width, 3))
    _compiled(_finish_rows)(positive, slope, mu, expected)
    _numpy_loops.finish_rows(positive, slope, mu, got)
    np.testing.assert_array_equal(got, expected)  # clamps, maxima and one product: exact


@pytest.mark.parametrize("geometry", ["ring", "sphere", "ue4"])
def test_small_and_large_paths_bake_the_same_texture(geometry, monkeypatch):
    monkeypatch.setattr(jit, "SMALL_WORK", 1 << 62)
    numpy_lut = bake_preintegrated("dEon2007", 64, 32, geometry=geometry)
    monkeypatch.setattr(jit, "SMALL_WORK", -1)
    numba_lut = bake_preintegrated("dEon2007", 64, 32, geometry=geometry)
    np.testing.assert_allclose(numpy_lut, numba_lut, rtol=0, atol=2e-7)  # float32 rounding at most
