"""The diffusion model's exact sphere answer: refinement, independent quadrature, limits, energy."""

import numpy as np
import pytest
from scipy import integrate

import dermis
from dermis.errors import DermisError
from dermis.reference.sphere_quadrature import (
    azimuthal_lit_integral,
    scattered_irradiance_sphere,
    sphere_band_factors,
    sphere_table,
)

PROFILES = ("dEon2007", "burley-hdrp", "burley-ue4")

# Theta values everywhere, bunched at the terminator where D changes fastest on large spheres.
THETA = np.concatenate([np.linspace(0.0, np.pi, 25), 0.5 * np.pi + np.linspace(-0.02, 0.02, 9)])


@pytest.mark.parametrize("name", PROFILES)
@pytest.mark.parametrize("radius", [1.0, 2.0, 10.0, 80.0])
def test_stable_under_refinement(name, radius):
    coarse = scattered_irradiance_sphere(name, radius, THETA)
    fine = scattered_irradiance_sphere(name, radius, THETA, order=32, panels=96)
    assert np.max(np.abs(coarse - fine)) < 1e-6


def _zero_crossing(a_coef, b_coef):
    """Azimuth in (0, pi) where A + B cos b changes sign, as a breakpoint hint for quad."""
    return [float(np.arccos(-a_coef / b_coef))] if abs(a_coef) < b_coef else None


def test_azimuthal_integral_matches_quad():
    for a_coef, b_coef in [(0.3, 0.5), (-0.2, 0.7), (0.6, 0.4), (-0.6, 0.4), (0.0, 1.0)]:
        half, _ = integrate.quad(
            lambda b, a_coef=a_coef, b_coef=b_coef: max(0.0, a_coef + b_coef * np.cos(b)),
            0.0,
            np.pi,
            points=_zero_crossing(a_coef, b_coef),
            limit=200,
            epsabs=1e-14,
        )
        expected = 2.0 * half
        assert azimuthal_lit_integral(a_coef, b_coef) == pytest.approx(expected, abs=1e-10)


def _double_quad_sphere(variance, radius, theta):
    """D(theta) for one 2-D Gaussian by nested scipy quad over geodesic angle a and azimuth b."""

    def kernel(a):
        chord2 = (2.0 * radius * np.sin(0.5 * a)) ** 2
        return np.exp(-chord2 / (2.0 * variance)) * radius**2 * np.sin(a)

    def lit(a):
        a_coef, b_coef = np.cos(theta) * np.cos(a), np.sin(theta) * np.sin(a)

        def inner(b):
            return max(0.0, a_coef + b_coef * np.cos(b))

        value, _ = integrate.quad(
            inner, 0.0, np.pi, points=_zero_crossing(a_coef, b_coef), limit=100, epsabs=1e-13, epsrel=1e-11
        )
        return 2.0 * value

    kinks = sorted({abs(0.5 * np.pi - theta), np.pi - abs(0.5 * np.pi - theta)})
    numerator, _ = integrate.quad(
        lambda a: kernel(a) * lit(a), 0.0, np.pi, points=kinks, limit=200, epsabs=1e-12, epsrel=1e-10
    )
    denominator, _ = integrate.quad(
        lambda a: 2.0 * np.pi * kernel(a), 0.0, np.pi, limit=400, epsabs=1e-13, epsrel=1e-12
    )
    return numerator / denominator


@pytest.mark.parametrize("theta", [0.3, 1.9])
def test_matches_nested_scipy_quad(theta):
    variance, radius = 1.99, 3.0
    profile = dermis.profiles.GaussianSum([variance], [1.0])
    ours = scattered_irradiance_sphere(profile, radius, theta)[0]
    assert ours == pytest.approx(_double_quad_sphere(variance, radius, theta), abs=1e-8)


def test_published_sphere_values():
    # Penner & Borshukov's sphere integral, d'Eon profile, red channel, r = 2 mm, at
    # N.L = -0.5 / 0 / 0.5 / 1, to 4 decimals (docs/preintegrated.md#reference-values).
    expected = [0.0523, 0.1281, 0.4346, 0.7883]
    values = scattered_irradiance_sphere("dEon2007", 2.0, np.arccos([-0.5, 0.0, 0.5, 1.0]))[:, 0]
    assert values == pytest.approx(expected, abs=6e-5)


def test_published_band_factors():
    # von Mises-Fisher closed form for the d'Eon Gaussians (docs/sh.md#band-factors-of-a-sphere).
    s2mm = sphere_band_factors("dEon2007", 2.0)
    assert s2mm[1, 0] == pytest.approx(0.7647, abs=6e-5)
    assert s2mm[2, 0] == pytest.approx(0.5914, abs=6e-5)
    s1mm = sphere_band_factors("dEon2007", 1.0)
    assert s1mm[1] == pytest.approx([0.639, 0.938, 0.976], abs=6e-4)
    assert s1mm[2] == pytest.approx([0.497, 0.846, 0.934], abs=6e-4)
    assert s1mm[0] == pytest.approx([1.0, 1.0, 1.0], abs=1e-14)


def test_band_factors_of_one_gaussian_match_von_mises_fisher():
    variance, radius = 0.567, 1.5
    kappa = radius**2 / variance
    k1 = 1.0 / np.tanh(kappa) - 1.0 / kappa
    k2 = 1.0 - 3.0 * k1 / kappa
    factors = sphere_band_factors(dermis.profiles.GaussianSum([variance], [1.0]), radius)
    assert factors[1, 0] == pytest.approx(k1, abs=1e-10)
    assert factors[2, 0] == pytest.approx(k2, abs=1e-10)


@pytest.mark.parametrize("name", PROFILES)
def test_flat_limit_is_lambert(name):
    theta = np.linspace(0.0, np.pi, 181)
    lambert = np.maximum(np.cos(theta), 0.0)[:, None]
    error_1e3 = np.max(np.abs(scattered_irradiance_sphere(name, 1e3, theta) - lambert))
    error_1e4 = np.max(np.abs(scattered_irradiance_sphere(name, 1e4, theta) - lambert))
    assert error_1e4 < 5e-4
    assert error_1e4 < 0.2 * error_1e3  # the error shrinks like 1 / rho


@pytest.mark.parametrize("name", PROFILES)
@pytest.mark.parametrize("radius", [0.7, 2.0, 25.0])
def test_energy_equals_incident_power(name, radius):
    # Int_S D dA = pi rho^2 (the light's power) <=> Int_{-1}^{1} D(mu) dmu = 1/2.
    table = sphere_table(name, radius)
    mu = np.linspace(-1.0, 1.0, 400_001)
    assert np.trapezoid(table(mu), mu, axis=0) == pytest.approx([0.5, 0.5, 0.5], abs=2e-7)


@pytest.mark.parametrize("name", PROFILES)
@pytest.mark.parametrize("radius", [2.0, 80.0])
def test_table_interpolates_the_direct_answer(name, radius):
    rng = np.random.default_rng(3)
    theta = np.concatenate([rng.uniform(0.0, np.pi, 300), 0.5 * np.pi + rng.normal(0.0, 0.005, 100)])
    theta = np.clip(theta, 0.0, np.pi)
    table = sphere_table(name, radius)
    direct = scattered_irradiance_sphere(name, radius, theta)
    assert np.max(np.abs(table(np.cos(theta)) - direct)) < 1e-6


@pytest.mark.parametrize("name", ["dEon2007", "burley-hdrp"])
@pytest.mark.parametrize("radius", [2.0, 5.0, 40.0])
def test_agrees_with_the_sphere_lut_baker(name, radius):
    # Two independent implementations of the same integral.
    from dermis.bake.preintegrated import evaluate_preintegrated

    mu = np.linspace(-1.0, 1.0, 41)
    ours = scattered_irradiance_sphere(name, radius, np.arccos(mu))
    theirs = evaluate_preintegrated(name, mu, 1.0 / radius, geometry="sphere")
    assert np.max(np.abs(ours - theirs)) <= 1e-5


def test_band_factors_agree_with_the_zh_baker():
    from dermis.bake.zh import sphere_band_factors as zh_band_factors

    for name in ("burley-ue4", "dEon2007"):
        for radius in (1.0, 4.0):
            ours = sphere_band_factors(name, radius)
            theirs = zh_band_factors(name, [1.0 / radius])[:, 0, :]  # (band, channel)
            assert np.max(np.abs(ours - theirs)) <= 1e-6


def test_rejects_bad_input():
    with pytest.raises(DermisError):
        scattered_irradiance_sphere("dEon2007", -1.0, 0.5)
    with pytest.raises(DermisError):
        scattered_irradiance_sphere("dEon2007", 2.0, np.nan)
    with pytest.raises(DermisError):
        sphere_table("dEon2007", 2.0, step=0.0)
    with pytest.raises(DermisError):
        sphere_band_factors("dEon2007", 2.0, max_band=-1)
