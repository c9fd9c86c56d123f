"""The dipole of Jensen et al. (2001) against its formulas, typed here from the paper."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

import dermis
from dermis.profiles import Dipole


def paper_dipole(r, sigma_a, sigma_s_prime, eta):
    """R_d(r) of Jensen et al. 2001 for one channel, written out from the paper."""
    sigma_t = sigma_a + sigma_s_prime
    alpha = sigma_s_prime / sigma_t
    sigma_tr = math.sqrt(3.0 * sigma_a * sigma_t)
    f_dr = -1.440 / eta**2 + 0.710 / eta + 0.668 + 0.0636 * eta
    a = (1.0 + f_dr) / (1.0 - f_dr)
    z_r = 1.0 / sigma_t
    z_v = z_r * (1.0 + 4.0 / 3.0 * a)
    d_r = math.sqrt(r * r + z_r * z_r)
    d_v = math.sqrt(r * r + z_v * z_v)
    return (
        alpha
        / (4.0 * math.pi)
        * (
            z_r * (sigma_tr * d_r + 1.0) * math.exp(-sigma_tr * d_r) / d_r**3
            + z_v * (sigma_tr * d_v + 1.0) * math.exp(-sigma_tr * d_v) / d_v**3
        )
    )


def paper_total(sigma_a, sigma_s_prime, eta):
    """Total diffuse reflectance alpha'/2 (1 + e^{-4/3 A sqrt(3(1-alpha'))}) e^{-sqrt(3(1-alpha'))}."""
    alpha = sigma_s_prime / (sigma_a + sigma_s_prime)
    f_dr = -1.440 / eta**2 + 0.710 / eta + 0.668 + 0.0636 * eta
    a = (1.0 + f_dr) / (1.0 - f_dr)
    root = math.sqrt(3.0 * (1.0 - alpha))
    return alpha / 2.0 * (1.0 + math.exp(-4.0 / 3.0 * a * root)) * math.exp(-root)


SKIN = {
    "jensen-skin1": ((0.032, 0.17, 0.48), (0.74, 0.88, 1.01)),
    "jensen-skin2": ((0.013, 0.070, 0.145), (1.09, 1.59, 1.79)),
}


@pytest.mark.parametrize("name", sorted(SKIN))
def test_presets_are_jensen_measured_skin(name):
    item = dermis.profile(name)
    sigma_a, sigma_s_prime = SKIN[name]
    np.testing.assert_array_equal(item.sigma_a, sigma_a)
    np.testing.assert_array_equal(item.sigma_s_prime, sigma_s_prime)
    np.testing.assert_array_equal(item.eta, 1.3)


@pytest.mark.parametrize("name", sorted(SKIN))
@pytest.mark.parametrize("r", [0.0, 0.05, 0.7, 3.0, 12.0])
def test_reflectance_matches_paper_formula(name, r):
    sigma_a, sigma_s_prime = SKIN[name]
    expected = [paper_dipole(r, sigma_a[ch], sigma_s_prime[ch], 1.3) for ch in range(3)]
    np.testing.assert_allclose(dermis.profile(name).reflectance(r), expected, rtol=1e-13)


@pytest.mark.parametrize("eta", [1.0, 1.3, 1.4, 2.0])
def test_total_reflectance_closed_form_and_numeric_integral(eta):
    item = Dipole([0.01, 0.1, 1.0], [2.0, 1.0, 0.5], eta)
    closed = [paper_total(a, s, eta) for a, s in zip(item.sigma_a, item.sigma_s_prime, strict=True)]
    np.testing.assert_allclose(item.total_reflectance(), closed, rtol=1e-13)
    for ch in range(3):
        numeric = quad(
            lambda r, ch=ch: 2 * math.pi * r * paper_dipole(r, item.sigma_a[ch], item.sigma_s_prime[ch], eta),
            0.0,
            np.inf,
            epsabs=0.0,
            epsrel=1e-12,
            limit=400,
        )[0]
        assert numeric == pytest.approx(closed[ch], rel=1e-9)


def test_index_matched_boundary_has_no_reflection():
    # eta = 1: F_dr = 0.0016 (the fit is not exactly zero there), so A ~ 1 and z_v ~ 7/3 z_r.
    item = Dipole(0.1, 1.0, 1.0)
    z_r, z_v = item.source_depths
    np.testing.assert_allclose(z_v / z_r, 1 + 4 / 3 * (1.0016 / 0.9984), rtol=1e-12)


def test_more_absorption_reflects_less_and_nearer():
    weak, strong = Dipole(0.01, 1.0), Dipole(0.3, 1.0)
    assert np.all(strong.total_reflectance() < weak.total_reflectance())
    assert np.all(strong.inverse_cdf(0.5) < weak.inverse_cdf(0.5))


@pytest.mark.parametrize(
    "args",
    [
        (0.0, 1.0, 1.3),
        (-0.1, 1.0, 1.3),
        (0.1, 0.0, 1.3),
        (0.1, 1.0, 0.0),
        (0.1, 1.0, -1.3),
        (0.1, 1.0, 0.8),
        (0.1, 1.0, 5.0),
        (np.nan, 1.0, 1.3),
        ((0.1, 0.2), 1.0, 1.3),
        ("a", 1.0, 1.3),
    ],
)
def test_invalid_parameters_raise(args):
    with pytest.raises(dermis.DermisError):
        Dipole(*args)
