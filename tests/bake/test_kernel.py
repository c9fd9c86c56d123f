"""Tests of the separable SSS kernels and the Burley disk samples (dermis.bake.kernel)."""

import numpy as np
import pytest
from scipy import integrate, special, stats

from _published import DEON2007_VARIANCES, DEON2007_WEIGHTS
from dermis.bake.kernel import (
    CONSTANT_GOLDEN_ANGLE,
    bake_kernel,
    burley_disk_samples,
    burley_disk_weights,
    default_radius,
    kernel_from_profile,
    kernel_offsets,
    normalised_kernel,
)
from dermis.errors import DermisError
from dermis.profiles import Burley, GaussianSum

# Preset kernels printed in SeparableSSS.h (SSSS_QUALITY 2, 1, 0) of the repository
# iryoku/separable-sss (Jimenez & Gutierrez 2012), computed there by SeparableSSS::calculateKernel
# with strength (0.48, 0.41, 0.28) and falloff (1.0, 0.37, 0.3). Rows: (r, g, b weight, offset).
PRESET_25 = [
    (0.530605, 0.613514, 0.739601, 0),
    (0.000973794, 1.11862e-005, 9.43437e-007, -3),
    (0.00333804, 7.85443e-005, 1.2945e-005, -2.52083),
    (0.00500364, 0.00020094, 5.28848e-005, -2.08333),
    (0.00700976, 0.00049366, 0.000151938, -1.6875),
    (0.0094389, 0.00139119, 0.000416598, -1.33333),
    (0.0128496, 0.00356329, 0.00132016, -1.02083),
    (0.017924, 0.00711691, 0.00347194, -0.75),
    (0.0263642, 0.0119715, 0.00684598, -0.520833),
    (0.0410172, 0.0199899, 0.0118481, -0.333333),
    (0.0493588, 0.0367726, 0.0219485, -0.1875),
    (0.0402784, 0.0657244, 0.04631, -0.0833333),
    (0.0211412, 0.0459286, 0.0378196, -0.0208333),
    (0.0211412, 0.0459286, 0.0378196, 0.0208333),
    (0.0402784, 0.0657244, 0.04631, 0.0833333),
    (0.0493588, 0.0367726, 0.0219485, 0.1875),
    (0.0410172, 0.0199899, 0.0118481, 0.333333),
    (0.0263642, 0.0119715, 0.00684598, 0.520833),
    (0.017924, 0.00711691, 0.00347194, 0.75),
    (0.0128496, 0.00356329, 0.00132016, 1.02083),
    (0.0094389, 0.00139119, 0.000416598, 1.33333),
    (0.00700976, 0.00049366, 0.000151938, 1.6875),
    (0.00500364, 0.00020094, 5.28848e-005, 2.08333),
    (0.00333804, 7.85443e-005, 1.2945e-005, 2.52083),
    (0.000973794, 1.11862e-005, 9.43437e-007, 3),
]
PRESET_17 = [
    (0.536343, 0.624624, 0.748867, 0),
    (0.00317394, 0.000134823, 3.77269e-005, -2),
    (0.0100386, 0.000914679, 0.000275702, -1.53125),
    (0.0144609, 0.00317269, 0.00106399, -1.125),
    (0.0216301, 0.00794618, 0.00376991, -0.78125),
    (0.0347317, 0.0151085, 0.00871983, -0.5),
    (0.0571056, 0.0287432, 0.0172844, -0.28125),
    (0.0582416, 0.0659959, 0.0411329, -0.125),
    (0.0324462, 0.0656718, 0.0532821, -0.03125),
    (0.0324462, 0.0656718, 0.0532821, 0.03125),
    (0.0582416, 0.0659959, 0.0411329, 0.125),
    (0.0571056, 0.0287432, 0.0172844, 0.28125),
    (0.0347317, 0.0151085, 0.00871983, 0.5),
    (0.0216301, 0.00794618, 0.00376991, 0.78125),
    (0.0144609, 0.00317269, 0.00106399, 1.125),
    (0.0100386, 0.000914679, 0.000275702, 1.53125),
    (0.00317394, 0.000134823, 3.77269e-005, 2),
]
PRESET_11 = [
    (0.560479, 0.669086, 0.784728, 0),
    (0.00471691, 0.000184771, 5.07566e-005, -2),
    (0.0192831, 0.00282018, 0.00084214, -1.28),
    (0.03639, 0.0130999, 0.00643685, -0.72),
    (0.0821904, 0.0358608, 0.0209261, -0.32),
    (0.0771802, 0.113491, 0.0793803, -0.08),
    (0.0771802, 0.113491, 0.0793803, 0.08),
    (0.0821904, 0.0358608, 0.0209261, 0.32),
    (0.03639, 0.0130999, 0.00643685, 0.72),
    (0.0192831, 0.00282018, 0.00084214, 1.28),
    (0.00471691, 0.000184771, 5.07565e-005, 2),
]

# The presets are printed with 6 significant digits (relative rounding up to 5e-6) from float32
# arithmetic (about 1e-6 more); 1e-5 relative covers both and still catches any wrong constant.
PRESET_RTOL = 1e-5

# Unity HDRP's default skin scattering distance, mm (Golubev 2018), and Burley's closed-form CDF
# (Christensen & Burley 2015, section 5), typed here independently of dermis.
HDRP_D = np.array([0.7569, 0.3216, 0.2])


def burley_cdf(r, d):
    return 1.0 - 0.25 * np.exp(-r / d) - 0.75 * np.exp(-r / (3.0 * d))


@pytest.mark.parametrize("samples, preset", [(25, PRESET_25), (17, PRESET_17), (11, PRESET_11)])
def test_bake_kernel_reproduces_the_separable_sss_presets(samples, preset):
    kernel = bake_kernel(samples)
    assert kernel.shape == (samples, 4)
    assert kernel.dtype == np.float32
    np.testing.assert_allclose(kernel, np.array(preset), rtol=PRESET_RTOL, atol=1e-9)


def test_the_presets_are_not_met_by_other_parameters():
    with pytest.raises(AssertionError):
        np.testing.assert_allclose(bake_kernel(17, falloff=(1.0, 0.4, 0.3)), PRESET_17, rtol=PRESET_RTOL)
    with pytest.raises(AssertionError):
        np.testing.assert_allclose(bake_kernel(17, strength=(0.5, 0.41, 0.28)), PRESET_17, rtol=PRESET_RTOL)


@pytest.mark.parametrize("samples", [3, 7, 11, 17, 21, 25, 63])
@pytest.mark.parametrize("falloff", [(1.0, 0.37, 0.3), (0.2, 0.5, 2.0), 1.0])
def test_normalised_kernel_sums_to_one_per_channel(samples, falloff):
    kernel = normalised_kernel(samples, falloff)
    np.testing.assert_allclose(kernel[:, :3].sum(axis=0), 1.0, rtol=0, atol=2e-6)
    assert np.all(kernel[:, :3] > 0)


@pytest.mark.parametrize("strength", [(0.48, 0.41, 0.28), (0.0, 0.5, 1.0)])
def test_strength_keeps_the_sum_and_mixes_in_the_sharp_image(strength):
    unit = normalised_kernel(17).astype(np.float64)
    kernel = bake_kernel(17, strength=strength).astype(np.float64)
    strength = np.array(strength)
    np.testing.assert_allclose(kernel[:, :3].sum(axis=0), 1.0, atol=2e-6)
    np.testing.assert_allclose(kernel[0, :3], 1.0 - strength + strength * unit[0, :3], atol=1e-6)
    np.testing.assert_allclose(kernel[1:, :3], strength * unit[1:, :3], atol=1e-7)


def test_zero_strength_is_the_identity():
    kernel = bake_kernel(11, strength=0.0)
    np.testing.assert_array_equal(kernel[0, :3], 1.0)
    np.testing.assert_array_equal(kernel[1:, :3], 0.0)


@pytest.mark.parametrize("samples", [3, 11, 19, 21, 25])
def test_layout_is_centre_first_then_symmetric(samples):
    kernel = bake_kernel(samples)
    half = samples // 2
    extent = 3.0 if samples > 20 else 2.0
    assert kernel[0, 3] == 0.0
    negative, positive = kernel[1 : half + 1], kernel[half + 1 :]
    assert np.all(np.diff(negative[:, 3]) > 0) and np.all(negative[:, 3] < 0)  # outermost first
    assert np.all(np.diff(positive[:, 3]) > 0) and np.all(positive[:, 3] > 0)  # innermost first
    np.testing.assert_allclose(negative[0, 3], -extent, rtol=1e-7)
    np.testing.assert_allclose(positive[-1, 3], extent, rtol=1e-7)
    np.testing.assert_allclose(negative[::-1], positive * [1, 1, 1, -1], rtol=1e-6)


def test_offsets_are_quadratically_spaced():
    offsets = kernel_offsets(11)
    even = np.linspace(-2.0, 2.0, 11)
    np.testing.assert_allclose(offsets, np.sign(even) * even**2 / 2.0, atol=1e-15)


@pytest.mark.parametrize("samples", [0, 1, -5, 2, 16, 257, 1001, 3.5, True, "17", None, 11.0, np.float64(17)])
def test_bad_sample_counts_are_rejected(samples):
    # Counts are integers only (dermis.validation's policy): 11.0 is refused like "11".
    with pytest.raises(DermisError):
        bake_kernel(samples)


def test_numpy_integer_sample_count_is_accepted():
    np.testing.assert_array_equal(bake_kernel(np.int64(11)), bake_kernel(11))


@pytest.mark.parametrize(
    "strength, falloff",
    [(1.2, 1.0), (-0.1, 1.0), (np.nan, 1.0), ((0.5, 0.5), 1.0), (0.5, 0.0), (0.5, -1.0), (0.5, np.inf), (0.5, "x")],
)
def test_bad_strength_or_falloff_is_rejected(strength, falloff):
    with pytest.raises(DermisError):
        bake_kernel(17, strength=strength, falloff=falloff)


# ------------------------------------------------------------------------------ any profile
def test_kernel_from_a_gaussian_matches_erf_cell_integrals():
    variance = 0.8
    single = GaussianSum([variance], [[1.0, 1.0, 1.0]])
    radius = 3.0
    kernel = kernel_from_profile(single, 9, radius_mm=radius).astype(np.float64)
    offsets = np.sort(kernel[:, 3])
    np.testing.assert_allclose(
        offsets, np.linspace(-2, 2, 9) ** 2 * np.sign(np.linspace(-2, 2, 9)) * radius / 4, atol=1e-6
    )
    edges = np.concatenate([[offsets[0]], 0.5 * (offsets[1:] + offsets[:-1]), [offsets[-1]]])
    # The 1-D marginal of a 2-D Gaussian of variance v is the 1-D Gaussian of variance v.
    cdf = 0.5 * (1.0 + special.erf(edges / np.sqrt(2.0 * variance)))
    expected = np.diff(cdf) / (cdf[-1] - cdf[0])
    ascending = kernel[np.argsort(kernel[:, 3])]
    for channel in range(3):
        np.testing.assert_allclose(ascending[:, channel], expected, rtol=1e-5)


def test_kernel_from_deon_keeps_the_tails_relative_accuracy():
    # d'Eon & Luebke's (2007) skin, as published: blue's outer taps weigh ~1e-13.
    variances, weights = DEON2007_VARIANCES, DEON2007_WEIGHTS
    kernel = kernel_from_profile(GaussianSum(variances, weights), 25).astype(np.float64)
    ascending = kernel[np.argsort(kernel[:, 3])]
    offsets = ascending[:, 3]
    edges = np.concatenate([[offsets[0]], 0.5 * (offsets[1:] + offsets[:-1]), [offsets[-1]]])
    scale = np.sqrt(2.0 * variances)
    lo, hi = np.abs(edges[:-1, None]) / scale, np.abs(edges[1:, None]) / scale
    straddle = ((edges[:-1] < 0) & (edges[1:] > 0))[:, None]
    # Exact cells of the 1-D marginal (sum of 1-D Gaussians), with erfc away from the centre.
    cells = (
        np.where(straddle, 0.5 * (special.erf(lo) + special.erf(hi)), 0.5 * np.abs(special.erfc(lo) - special.erfc(hi)))
        @ weights
    )
    expected = cells / cells.sum(axis=0)
    assert expected[0, 2] < 1e-12  # the test reaches the far tail
    np.testing.assert_allclose(ascending[:, :3], expected, rtol=1e-5)


def test_kernel_from_burley_centre_weight_matches_quadrature():
    profile = Burley(1.0, HDRP_D)
    samples, radius = 11, 6.0
    kernel = kernel_from_profile(profile, samples, radius_mm=radius).astype(np.float64)
    half_cell = 0.5 * kernel[kernel[:, 3] > 0, 3].min()
    outer = kernel[:, 3].max()

    def strip_mass(h, d):
        # Reflectance inside |x| < h: radial density A (e^-r/d + e^-r/3d) / 4d times the share of the
        # circle of radius r inside the strip (all of it for r < h, 4 asin(h/r) / 2 pi beyond).
        def density(r):
            return (np.exp(-r / d) + np.exp(-r / (3 * d))) / (4 * d)

        inside = integrate.quad(density, 0, h)[0]
        beyond = integrate.quad(lambda r: density(r) * 2 * np.arcsin(h / r) / np.pi, h, np.inf, limit=200)[0]
        return inside + beyond

    for channel, d in enumerate(HDRP_D):
        expected = strip_mass(half_cell, d) / strip_mass(outer, d)
        assert kernel[0, channel] == pytest.approx(expected, rel=1e-4)
    assert np.all(np.isfinite(kernel))
    np.testing.assert_allclose(kernel[:, :3].sum(axis=0), 1.0, atol=2e-6)


def test_kernel_from_profile_strength_and_default_radius():
    variance = 0.5
    single = GaussianSum([variance], [[0.7, 0.7, 0.7]])
    expected_radius = np.sqrt(-2.0 * variance * np.log(0.01))  # 2-D Gaussian CDF = 0.99
    assert default_radius(single) == pytest.approx(expected_radius, rel=1e-8)
    kernel = kernel_from_profile(single, 7)
    assert kernel[:, 3].max() == pytest.approx(expected_radius, rel=1e-6)
    blurred = kernel_from_profile(single, 7, strength=0.25)
    np.testing.assert_allclose(blurred[1:, :3], 0.25 * kernel[1:, :3], rtol=1e-6)
    np.testing.assert_allclose(blurred[0, :3], 0.75 + 0.25 * kernel[0, :3], rtol=1e-6)


@pytest.mark.parametrize("radius", [0.0, -1.0, np.nan, "wide"])
def test_kernel_from_profile_rejects_bad_radius(radius):
    with pytest.raises(DermisError):
        kernel_from_profile("dEon2007", 11, radius_mm=radius)


def test_kernel_from_profile_rejects_unknown_profile():
    with pytest.raises(DermisError):
        kernel_from_profile("no-such-profile", 11)


# ------------------------------------------------------------------------------ Burley disk
@pytest.mark.parametrize("count", [1, 20, 80, 1000])
def test_disk_radii_follow_the_burley_cdf(count):
    samples = burley_disk_samples(Burley(1.0, HDRP_D), count).astype(np.float64)
    d = HDRP_D[0]  # the widest channel is sampled
    # Stratified inverse-CDF samples: the Kolmogorov-Smirnov distance is exactly 0.5 / count.
    statistic = stats.kstest(samples[:, 2], lambda r: burley_cdf(r, d)).statistic
    assert statistic == pytest.approx(0.5 / count, abs=2e-6)
    np.testing.assert_allclose(burley_cdf(samples[:, 2], d), (np.arange(count) + 0.5) / count, atol=2e-6)


def test_disk_positions_spiral_by_the_golden_angle():
    samples = burley_disk_samples("burley-hdrp", 64).astype(np.float64)
    np.testing.assert_allclose(np.hypot(samples[:, 0], samples[:, 1]), samples[:, 2], rtol=1e-6)
    azimuth = np.arctan2(samples[:, 1], samples[:, 0])
    step = np.angle(np.exp(1j * np.diff(azimuth)))
    np.testing.assert_allclose(step, np.angle(np.exp(1j * np.pi * (3 - np.sqrt(5)))), atol=1e-5)
    assert CONSTANT_GOLDEN_ANGLE == pytest.approx(2.399963229728653)


def test_disk_rcp_pdf_is_an_unbiased_estimator_of_the_albedo():
    albedo = np.array([0.9, 0.6, 0.3])
    profile = Burley(albedo, HDRP_D)
    samples = burley_disk_samples(profile, 4096).astype(np.float64)
    r = samples[:, 2:3]
    reflectance = albedo * (np.exp(-r / HDRP_D) + np.exp(-r / (3 * HDRP_D))) / (8 * np.pi * HDRP_D * r)
    estimate = (reflectance * samples[:, 3:4]).mean(axis=0)
    np.testing.assert_allclose(estimate, albedo, rtol=0.01)


def test_disk_weights_are_finite_and_normalised():
    profile = Burley(1.0, HDRP_D)
    samples = burley_disk_samples(profile, 40)
    weights = burley_disk_weights(profile, samples)
    assert weights.shape == (40, 3) and np.all(np.isfinite(weights)) and np.all(weights > 0)
    np.testing.assert_allclose(weights.sum(axis=0), 1.0, atol=1e-6)
    np.testing.assert_allclose(weights[:, 0], 1.0 / 40, rtol=1e-5)  # sampled channel: equal weights
    assert weights[0, 2] > weights[-1, 2]  # narrower blue puts its weight on the inner samples


def test_disk_channel_choice():
    profile = Burley(1.0, HDRP_D)
    blue = burley_disk_samples(profile, 16, channel=2).astype(np.float64)
    np.testing.assert_allclose(burley_cdf(blue[:, 2], HDRP_D[2]), (np.arange(16) + 0.5) / 16, atol=2e-6)


@pytest.mark.parametrize("count, channel", [(0, None), (-3, None), (10**6, None), (2.5, None), (8, 3), (8, -1)])
def test_disk_rejects_bad_input(count, channel):
    with pytest.raises(DermisError):
        burley_disk_samples("burley-hdrp", count, channel=channel)
