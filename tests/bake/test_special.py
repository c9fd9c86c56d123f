"""The bakers' own special functions (dermis.bake._special) against SciPy and closed forms."""

import math

import numpy as np
import pytest
import scipy.special

from dermis.bake import _special

#: Points across both branches of the Bessel functions, dense around the switch at x = 20.
X = np.concatenate([[0.0, 1e-300, 1e-12], np.geomspace(1e-8, 1e25, 4001), np.linspace(15.0, 25.0, 2001)])


@pytest.mark.parametrize("name", ["i0e", "i1e"])
def test_scaled_bessel_functions_match_scipy(name):
    ours, theirs = getattr(_special, name)(X), getattr(scipy.special, name)(X)
    # A few ulp of float64: the series' terms are all positive and the expansion's tail is < 1e-17.
    np.testing.assert_allclose(ours, theirs, rtol=4e-15, atol=0)


def test_scaled_bessel_limits():
    assert _special.i0e(0.0) == 1.0 and _special.i1e(0.0) == 0.0
    x = np.array([1e-9])
    # I0(x) = 1 + x^2/4 + ..., I1(x) = x/2 + ...: times e^-x at x -> 0.
    np.testing.assert_allclose(_special.i0e(x), np.exp(-x) * (1 + x * x / 4), rtol=1e-15)
    np.testing.assert_allclose(_special.i1e(x), np.exp(-x) * x / 2, rtol=1e-15)
    big = np.array([1e20])
    np.testing.assert_allclose(_special.i0e(big), 1 / np.sqrt(2 * np.pi * big), rtol=1e-15)
    np.testing.assert_allclose(_special.i1e(big), 1 / np.sqrt(2 * np.pi * big), rtol=1e-15)


def test_derivative_of_i0_is_i1_on_both_branches():
    # I0'(x) = I1(x): central differences of I0 = i0e e^x against I1, away from the switch point.
    for x in (3.0, 12.0, 30.0, 200.0):
        h = 1e-6 * x  # truncation ~h^2/6 and rounding ~1e-16/h, both far below the tolerance
        derivative = (_special.i0e(x + h) * math.exp(h) - _special.i0e(x - h) * math.exp(-h)) / (2 * h)
        assert derivative == pytest.approx(float(_special.i1e(x)), rel=1e-8)


def test_erf_and_gammaln_match_the_c_library_and_scipy():
    y = np.linspace(-6.0, 6.0, 241)
    np.testing.assert_allclose(_special.erf(y), scipy.special.erf(y), rtol=0, atol=4.5e-16)
    z = np.linspace(0.5, 300.0, 241)
    np.testing.assert_allclose(_special.gammaln(z), scipy.special.gammaln(z), rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize("name", ["i0e", "i1e"])
def test_negative_and_non_finite_arguments_behave_like_scipy(name):
    # I0 is even and I1 odd; NaN propagates and e^-x I(x) -> 0 at infinity.
    x = np.array([-30.0, -2.5, -1e-9, np.nan, np.inf, -np.inf])
    ours, theirs = getattr(_special, name)(x), getattr(scipy.special, name)(x)
    np.testing.assert_allclose(ours, theirs, rtol=4e-15, atol=0, equal_nan=True)
