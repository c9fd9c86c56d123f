"""Tests of the skin ZH transfer (dermis.bake.zh) against independent integrals and published values."""

import json
from fractions import Fraction

import numpy as np
import pytest
from scipy import integrate

import dermis
from dermis import DermisError
from dermis.bake.preintegrated import evaluate_preintegrated
from dermis.bake.zh import (
    bake_zh,
    lut_curvatures,
    sphere_band_factors,
    vmf_band_ratios,
    write_zh_lut,
    zh_lookup,
    zh_ring,
    zh_seed_mc,
    zh_sphere,
    zh_transfer,
)

# Lambert's ZH, from the closed forms pi Y00, 2 pi/3 Y1, pi/4 Y20' (Ramamoorthi & Hanrahan 2001).
LAMBERT = np.array(
    [np.pi * 0.5 / np.sqrt(np.pi), 2 * np.pi / 3 * np.sqrt(3 / (4 * np.pi)), np.pi / 4 * np.sqrt(5 / (4 * np.pi))]
)
LEGENDRE = (lambda m: 1.0, lambda m: m, lambda m: 0.5 * (3 * m * m - 1))
ZH_NORM = np.sqrt((2 * np.arange(3) + 1) / (4 * np.pi))


def test_lambert_constants_are_the_published_ones():
    np.testing.assert_allclose(LAMBERT, [0.886227, 1.023327, 0.495416], atol=5e-7)


def test_deon_band_factors_match_the_reference_values():
    s = sphere_band_factors("dEon2007", [0.5, 1.0])
    assert s[1, 0, 0] == pytest.approx(0.7647, abs=5e-5)
    assert s[2, 0, 0] == pytest.approx(0.5914, abs=5e-5)
    np.testing.assert_allclose(s[1, 1], [0.639, 0.938, 0.976], atol=5e-4)
    np.testing.assert_allclose(s[2, 1], [0.497, 0.846, 0.934], atol=5e-4)
    np.testing.assert_array_equal(s[0], 1.0)


def _band_factor_by_quad(profile, radius, band, channel):
    """s_l = Int R(chord) P_l(cos g) dw / Int R dw with scipy quad, in chord length s."""

    def density(s):
        return 2 * np.pi * s * profile.reflectance(s)[channel]

    def weighted(s):
        return density(s) * LEGENDRE[band](1 - 0.5 * (s / radius) ** 2)

    edge = 2 * radius
    breaks = [p for p in (0.05, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0) if p < edge]
    numerator = integrate.quad(weighted, 0, edge, points=breaks, limit=400, epsabs=1e-13, epsrel=1e-12)[0]
    denominator = integrate.quad(density, 0, edge, points=breaks, limit=400, epsabs=1e-13, epsrel=1e-12)[0]
    return numerator / denominator


@pytest.mark.parametrize("name", ["dEon2007", "burley-hdrp"])
@pytest.mark.parametrize("curvature", [0.05, 0.5, 2.0])
def test_band_factors_agree_with_adaptive_quadrature(name, curvature):
    profile = dermis.profile(name)
    s = sphere_band_factors(profile, [curvature])
    for band in (1, 2):
        for channel in range(3):
            expected = _band_factor_by_quad(profile, 1 / curvature, band, channel)
            assert s[band, 0, channel] == pytest.approx(expected, abs=1e-6)


def _vmf_moments_exact(kappa, terms=90):
    """Int_{-1}^{1} e^{kappa mu} P_l(mu) dmu, l = 0..2, by the exponential series in exact rationals."""
    k = Fraction(kappa)

    def even(n):  # Int mu^n dmu
        return Fraction(2, n + 1) if n % 2 == 0 else Fraction(0)

    totals = [Fraction(0)] * 3
    term = Fraction(1)
    for n in range(terms):
        totals[0] += term * even(n)
        totals[1] += term * even(n + 1)
        totals[2] += term * (3 * even(n + 2) - even(n)) / 2
        term = term * k / (n + 1)
    return [float(t) for t in totals]


def test_generic_quadrature_path_matches_the_gaussian_closed_form():
    from dermis.bake.zh import _band_factors_gaussians, _band_factors_quadrature

    profile = dermis.profile("dEon2007")
    radius = 1 / np.array([0.002, 0.05, 0.5, 3.0])
    np.testing.assert_allclose(
        _band_factors_quadrature(profile, radius), _band_factors_gaussians(*profile.gaussians, radius), atol=1e-10
    )


def test_vmf_ratios_closed_form_series_and_limits():
    kappa = np.array([1e-6, 0.3, 0.999999, 1.000001, 3.0, 50.0])
    ratios = vmf_band_ratios(kappa)
    for k, (k0, k1, k2) in zip(kappa, ratios, strict=True):
        if k < 5:
            z = _vmf_moments_exact(k)
        else:
            z = [
                integrate.quad(
                    lambda m, k=k, l=l: np.exp(k * (m - 1)) * LEGENDRE[l](m),
                    -1,
                    1,
                    points=[1 - 10 / k],
                    epsabs=0,
                    epsrel=1e-13,
                )[0]
                for l in range(3)
            ]
        assert k0 == 1.0
        # relative, also for the tiny ratios at kappa = 1e-6 (the series branch): measured <= 4e-15
        # (k_2 = 1 - 3 k_1 / kappa loses a factor 15 near kappa = 1); the kappa = 50 quad is good to 1e-13
        assert k1 == pytest.approx(z[1] / z[0], rel=1e-13, abs=0)
        assert k2 == pytest.approx(z[2] / z[0], rel=1e-13, abs=0)
    # very concentrated lobes: coth = 1 in double precision, k_1 = 1 - 1/kappa, k_2 = 1 - 3/kappa + 3/kappa^2
    np.testing.assert_allclose(vmf_band_ratios(1e9), [1.0, 1 - 1e-9, 1 - 3e-9 + 3e-18], rtol=1e-15)
    np.testing.assert_array_equal(vmf_band_ratios(np.inf), [1.0, 1.0, 1.0])


def _zh_by_theta_quadrature(transfer, order=160):
    """z_l = 2 pi c_l Int_0^pi f P_l sin by Gauss-Legendre on [0, pi/2] and [pi/2, pi] separately."""
    x, w = np.polynomial.legendre.leggauss(order)
    theta = np.concatenate([0.25 * np.pi * (x + 1), 0.25 * np.pi * (x + 3)])
    weights = np.concatenate([w, w]) * 0.25 * np.pi
    f = transfer(np.cos(theta))  # (q, 3)
    mu = np.cos(theta)
    return np.stack(
        [2 * np.pi * ZH_NORM[l] * np.einsum("q,qc->c", weights * np.sin(theta) * LEGENDRE[l](mu), f) for l in range(3)]
    )


@pytest.mark.parametrize("curvature", [0.1, 0.5, 1.5])
def test_sphere_zh_is_the_projection_of_the_sphere_lut(curvature):
    expected = _zh_by_theta_quadrature(lambda mu: evaluate_preintegrated("dEon2007", mu, curvature, geometry="sphere"))
    np.testing.assert_allclose(zh_sphere("dEon2007", [curvature])[:, 0], expected, atol=1e-6)


def _ring_zh_by_swapped_integrals(profile, curvature, theta_max=np.pi):
    """Independent ring ZH: z_l = Int k(x) g_l(x) dx / Int k dx, g_l(x) = 2 pi c_l Int sat(cos(t + x)) P_l sin dt.

    The theta integral of a trigonometric polynomial over the lit interval is done by quad, the x
    integral (kernel k(x) = K(2 r sin|x|/2), K the line-integrated profile) by quad with
    breakpoints at the kernel's scales.
    """
    radius = 1 / curvature

    def kernel(x, channel):
        return profile.line_integrated(2 * radius * abs(np.sin(0.5 * x)))[channel]

    def g(x, band):
        # lit where -pi/2 < t + x < pi/2 (mod 2 pi), t in [0, theta_max]
        pieces = []
        for lo, hi in (
            (-0.5 * np.pi - x, 0.5 * np.pi - x),
            (1.5 * np.pi - x, 2.5 * np.pi - x),
            (-2.5 * np.pi - x, -1.5 * np.pi - x),
        ):
            a, b = max(lo, 0.0), min(hi, theta_max)
            if b > a:
                pieces.append(
                    integrate.quad(lambda t: np.cos(t + x) * LEGENDRE[band](np.cos(t)) * np.sin(t), a, b, epsabs=1e-14)[
                        0
                    ]
                )
        return 2 * np.pi * ZH_NORM[band] * sum(pieces)

    scale = np.sqrt(np.max(profile.gaussians[0])) / radius
    points = sorted(
        {p for p in (0.01 * scale, 0.1 * scale, scale, 0.5 * np.pi) if p < np.pi}
        | {-p for p in (0.01 * scale, 0.1 * scale, scale, 0.5 * np.pi) if p < np.pi}
        | {0.0}
    )
    out = np.empty((3, 3))
    for channel in range(3):
        norm = integrate.quad(kernel, -np.pi, np.pi, args=(channel,), points=points, limit=400, epsabs=1e-13)[0]
        for band in range(3):
            out[band, channel] = (
                integrate.quad(
                    lambda x, channel=channel, band=band: kernel(x, channel) * g(x, band),
                    -np.pi,
                    np.pi,
                    points=points,
                    limit=400,
                    epsabs=1e-12,
                )[0]
                / norm
            )
    return out


@pytest.mark.parametrize("curvature", [0.25, 1.0])
def test_ring_zh_agrees_with_swapped_order_integration(curvature):
    profile = dermis.profile("dEon2007")
    expected = _ring_zh_by_swapped_integrals(profile, curvature)
    np.testing.assert_allclose(zh_ring(profile, [curvature])[:, 0], expected, atol=1e-6)


def test_ring_transfer_goes_past_ninety_degrees():
    full = zh_ring("dEon2007", [0.5])
    upper = zh_ring("dEon2007", [0.5], theta_max=0.5 * np.pi)
    expected_upper = _ring_zh_by_swapped_integrals(dermis.profile("dEon2007"), 0.5, theta_max=0.5 * np.pi)
    np.testing.assert_allclose(upper[:, 0], expected_upper, atol=1e-6)
    # light wrapping past the terminator adds to z_0 and, weighted by P_1 < 0 there, takes from z_1
    assert np.all(full[0] > upper[0] + 1e-3)
    assert np.all(full[1] < upper[1])


@pytest.mark.parametrize("method", ["sphere", "ring"])
def test_exact_methods_reduce_to_lambert_for_flat_skin(method):
    z = zh_transfer("dEon2007", [1e-4, 0.0], method=method)
    np.testing.assert_allclose(z, np.broadcast_to(LAMBERT[:, None, None], z.shape), atol=2e-6)


def test_seed_mc_reduces_to_lambert_plus_noise_for_flat_skin():
    samples = 30000
    z = zh_seed_mc("dEon2007", [1e-4] * 8, samples=samples, seed=3)
    # per-sample standard deviation of the estimator of z_l for f = cos on [0, pi/2] (by quadrature)
    for band in range(3):

        def g(t, band=band):
            return 2 * np.pi * ZH_NORM[band] * np.cos(t) * LEGENDRE[band](np.cos(t)) * np.sin(t) * 0.5 * np.pi

        mean = integrate.quad(g, 0, 0.5 * np.pi)[0] / (0.5 * np.pi)
        second = integrate.quad(lambda t: g(t) ** 2, 0, 0.5 * np.pi)[0] / (0.5 * np.pi)
        sigma = np.sqrt((second - mean**2) / samples)
        assert mean == pytest.approx(LAMBERT[band], rel=1e-9)
        errors = z[band] - LAMBERT[band]
        assert np.all(np.abs(errors) < 5 * sigma)
        assert np.sqrt(np.mean(errors**2)) > 0.2 * sigma  # it is noisy, not exact


def test_seed_mc_error_halves_when_samples_quadruple():
    # every texel draws its own samples, so 24 copies of each curvature are 24 independent runs
    curvature = np.repeat([0.1, 0.3, 0.5, 0.8], 24)
    reference = zh_ring("dEon2007", curvature[::24], theta_max=0.5 * np.pi)
    rms = []
    for samples in (500, 2000, 8000):
        errors = zh_seed_mc("dEon2007", curvature, samples=samples, seed=samples) - np.repeat(reference, 24, axis=1)
        rms.append(np.sqrt(np.mean(errors**2)))
    ratios = np.array(rms[:-1]) / np.array(rms[1:])
    assert np.all((ratios > 1.6) & (ratios < 2.5)), ratios


def _seed_mc_per_row(profile, curvature, samples, seed):
    """The 2017 blog's estimator spelled out row by row: the ring D from point evaluation on 2049
    uniform theta, np.interp at each row's own block of uniform draws, then the Monte Carlo sum."""
    rng = np.random.default_rng(seed)
    grid = np.linspace(0.0, 0.5 * np.pi, 2049)
    out = np.empty((3, curvature.size, 3))
    for row, kappa in enumerate(curvature):
        table = evaluate_preintegrated(profile, np.cos(grid), kappa, "ring")
        theta = rng.uniform(0.0, 0.5 * np.pi, samples)
        values = np.stack([np.interp(theta, grid, table[:, c]) for c in range(3)], axis=-1)
        for band in range(3):
            legendre = LEGENDRE[band](np.cos(theta)) * np.ones(samples)
            integrand = (legendre * np.sin(theta))[:, None] * values
            out[band, row] = 2.0 * np.pi * ZH_NORM[band] * (0.5 * np.pi / samples) * integrand.sum(axis=0)
    return out


@pytest.mark.parametrize("name", ["dEon2007", "burley-hdrp"])
def test_seed_mc_equals_the_row_by_row_estimator(name):
    curvature = np.array([0.0, 0.02, 0.3, 1.5])
    expected = _seed_mc_per_row(dermis.profile(name), curvature, 5000, 4)
    np.testing.assert_allclose(zh_seed_mc(name, curvature, 5000, 4), expected, rtol=0, atol=1e-12)


def test_ring_zh_equals_point_evaluation_of_the_ring():
    from dermis.bake.zh import _ring_transfer, _terminator_rule

    theta, _ = _terminator_rule(np.pi)
    curvature = np.array([0.0, 0.01, 0.4, 0.4, 2.0])
    got = _ring_transfer(dermis.profile("dEon2007"), np.cos(theta), curvature)
    expected = evaluate_preintegrated("dEon2007", np.cos(theta)[None, :], curvature[:, None], "ring")
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-13)


def test_seed_mc_is_reproducible_and_seeded():
    a = bake_zh("dEon2007", 4, method="seed-mc", samples=1000, seed=7)
    b = bake_zh("dEon2007", 4, method="seed-mc", samples=1000, seed=7)
    c = bake_zh("dEon2007", 4, method="seed-mc", samples=1000, seed=8)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_sphere_transfer_conserves_energy_under_any_probe():
    # s_0 = 1: averaged over all normals, skin reflects as much probe light as Lambert
    from dermis.sh import sh_irradiance, sh_irradiance_zonal

    sh = np.random.default_rng(8).normal(size=(9, 3))
    z, w = np.polynomial.legendre.leggauss(16)
    phi = 2 * np.pi * np.arange(16) / 16
    r = np.sqrt(1 - z**2)
    normals = np.stack(
        [r[:, None] * np.cos(phi), r[:, None] * np.sin(phi), np.broadcast_to(z[:, None], (16, 16))], -1
    ).reshape(-1, 3)
    weights = np.repeat(w, 16) * 2 * np.pi / 16
    skin = sh_irradiance_zonal(sh, normals, zh_sphere("dEon2007", [0.8])[:, 0])
    lambert = sh_irradiance(sh, normals)
    np.testing.assert_allclose(weights @ skin, weights @ lambert, rtol=1e-12)
    assert np.abs(skin - lambert).max() > 0.05  # but distributes it differently


def test_bake_zh_layout_and_curvatures():
    lut = bake_zh("dEon2007", 8, kappa_max=0.4)
    assert lut.shape == (3, 8, 3) and lut.dtype == np.float32
    np.testing.assert_allclose(lut_curvatures(8, 0.4), 0.4 * (np.arange(8) + 0.5) / 8)
    np.testing.assert_allclose(lut, zh_sphere("dEon2007", 0.4 * (np.arange(8) + 0.5) / 8), rtol=1e-6)
    # more curvature, more blur: band factors fall monotonically, red (widest) below blue
    s = lut[1:] / LAMBERT[1:, None, None]
    assert np.all(np.diff(s, axis=1) < 0)
    assert np.all(s[..., 0] < s[..., 2])


def test_zh_lookup_interpolates_like_a_texture():
    lut = bake_zh("dEon2007", 16)
    centres = lut_curvatures(16)
    np.testing.assert_allclose(zh_lookup(lut, centres), np.moveaxis(lut, 1, 0), rtol=1e-7)
    halfway = 0.5 * (centres[3] + centres[4])
    np.testing.assert_allclose(zh_lookup(lut, halfway), 0.5 * (lut[:, 3] + lut[:, 4]), rtol=1e-7)
    np.testing.assert_allclose(zh_lookup(lut, [0.0, 5.0]), np.stack([lut[:, 0], lut[:, -1]]), rtol=1e-7)


def test_write_zh_lut_round_trip(tmp_path):
    lut = bake_zh("dEon2007", 32)
    path = write_zh_lut(tmp_path / "zh.exr", lut, "dEon2007")
    image = dermis.read_texture(path)
    assert image.shape == (3, 32, 3)
    np.testing.assert_allclose(image * LAMBERT[:, None, None], lut, rtol=1e-6)
    sidecar = json.loads((tmp_path / "zh.exr.json").read_text())
    assert sidecar["zh_method"] == "sphere" and sidecar["kappa_max_per_mm"] == 0.5
    assert sidecar["axes"][0]["name"] == "curvature"
    png = write_zh_lut(tmp_path / "zh.png", lut, "dEon2007")
    np.testing.assert_allclose(dermis.read_texture(png), image, atol=1e-4)


def test_bad_input_is_rejected():
    with pytest.raises(DermisError, match="method"):
        bake_zh("dEon2007", 8, method="monte-carlo")
    with pytest.raises(DermisError, match="width"):
        bake_zh("dEon2007", 0)
    with pytest.raises(DermisError, match="kappa_max"):
        bake_zh("dEon2007", 8, kappa_max=-1)
    with pytest.raises(DermisError, match="samples"):
        bake_zh("dEon2007", 8, method="seed-mc", samples=0)
    with pytest.raises(DermisError, match="curvature"):
        zh_sphere("dEon2007", [np.nan])
    with pytest.raises(DermisError, match="unknown profile"):
        bake_zh("no-such-skin", 8)
