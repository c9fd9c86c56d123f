"""Pre-integrated skin LUT: agreement with adaptive quadrature, limits, energy, layout, input checks.

The quadrature references below are written from the formulas (Penner & Borshukov 2011; the
sphere's azimuth in closed form), independently of dermis.bake's integrators.
"""

import numpy as np
import pytest
from scipy.integrate import quad, quad_vec

import dermis
from dermis.bake.preintegrated import bake_preintegrated, evaluate_preintegrated, evaluate_preintegrated_grid

PROFILES = ["dEon2007", "burley-hdrp"]


def _support_angle(profile, radius, limit):
    support = float(np.max(profile.support_radius(1e-12)))
    half_chord = support / (2.0 * radius)
    return limit if half_chord >= 1.0 else min(limit, 2.0 * np.arcsin(half_chord))


def ring_quad(profile, n_dot_l, curvature, half_range=np.pi, chord_scale=1.0):
    """Int sat(cos(theta + x)) K(2 r sin(|x|/2)) dx / Int K dx over [-half_range, half_range].

    K is even, so both integrals fold onto [0, x_max]; QUADPACK's extrapolation then handles the
    log singularity some line-integrated kernels have at x = 0, at an end of the interval.
    """
    radius, theta = 1.0 / curvature, np.arccos(n_dot_l)
    x_max = _support_angle(profile, radius / chord_scale, half_range)

    def kernel(x):
        return profile.line_integrated(chord_scale * 2.0 * radius * np.sin(x / 2.0))

    def lit(x):
        return max(0.0, np.cos(theta + x)) + max(0.0, np.cos(theta - x))

    kinks = sorted(v for v in (abs(np.pi / 2 - theta), np.pi / 2 + theta, 1.5 * np.pi - theta) if 0.0 < v < x_max)
    options = dict(epsabs=1e-12, epsrel=1e-11, limit=500)
    result = np.empty(3)
    for c in range(3):
        numerator = quad(lambda x, c=c: lit(x) * kernel(x)[c], 0.0, x_max, points=kinks or None, **options)[0]
        denominator = quad(lambda x, c=c: kernel(x)[c], 0.0, x_max, **options)[0]
        result[c] = numerator / (2.0 * denominator)
    return result


def sphere_quad(profile, n_dot_l, curvature):
    """Int f(a) R(2 r sin(a/2)) sin a da / Int R sin a da, f the closed-form azimuthal mean of sat."""
    radius, theta = 1.0 / curvature, np.arccos(n_dot_l)
    a_max = _support_angle(profile, radius, np.pi)

    def azimuthal(a):
        along, across = np.cos(theta) * np.cos(a), np.sin(theta) * np.sin(a)
        if along >= across:
            return along
        if along <= -across:
            return 0.0
        cut = np.arccos(-along / across)
        return (along * cut + across * np.sin(cut)) / np.pi

    def kernel(a):
        return profile.reflectance(2.0 * radius * np.sin(a / 2.0)) * np.sin(a)

    kinks = [v for v in (abs(np.pi / 2 - theta), np.pi / 2 + theta, 1.5 * np.pi - theta) if 0.0 < v < a_max]
    options = dict(epsabs=1e-13, epsrel=1e-11, limit=2000)
    lit = quad_vec(lambda a: azimuthal(a) * kernel(a), 0.0, a_max, points=kinks or None, **options)[0]
    total = quad_vec(kernel, 0.0, a_max, **options)[0]
    return lit / total


REFERENCES = {"ring": ring_quad, "sphere": sphere_quad}


# ----------------------------------------------------------------------------- published values
@pytest.mark.parametrize(
    "geometry, expected",
    [("ring", [0.0650, 0.1547, 0.4714, 0.8416]), ("sphere", [0.0523, 0.1281, 0.4346, 0.7883])],
)
def test_reference_values_dEon_red_at_2mm(geometry, expected):
    # docs/preintegrated.md#reference-values: d'Eon profile, red channel, r = 2 mm.
    got = evaluate_preintegrated("dEon2007", [-0.5, 0.0, 0.5, 1.0], 0.5, geometry)[:, 0]
    np.testing.assert_allclose(got, expected, atol=5e-5)


def test_sphere_band_factors_match_published_s1_s2():
    # docs/sh.md#band-factors-of-a-sphere: for the sphere geometry the ZH of D are s_l times Lambert's;
    # d'Eon red at r = 2 mm: s_1 = 0.7647, s_2 = 0.5914.
    mu, weight = _composite_gauss(-1.0, 1.0, 256, 8)
    d = evaluate_preintegrated("dEon2007", mu, 0.5, "sphere")[:, 0]
    lambert = np.maximum(mu, 0.0)
    for legendre, expected in ((mu, 0.7647), (0.5 * (3 * mu**2 - 1), 0.5914)):
        ratio = np.sum(weight * d * legendre) / np.sum(weight * lambert * legendre)
        assert ratio == pytest.approx(expected, abs=5e-5)


# ----------------------------------------------------------------------------- quadrature
@pytest.mark.parametrize("name", PROFILES)
@pytest.mark.parametrize("geometry", ["ring", "sphere"])
def test_baked_texels_match_adaptive_quadrature(name, geometry):
    width, height, kappa_max = 95, 48, 0.5  # odd: the N.L = 0 texel is its own mirror
    profile = dermis.profile(name)
    lut = bake_preintegrated(profile, width, height, geometry, kappa_max)
    rng = np.random.default_rng(7)
    worst = 0.0
    # The reference is slow for Burley's log-singular ring kernel: fewer texels there.
    for _ in range(20 if (name, geometry) == ("burley-hdrp", "ring") else 60):
        i, j = rng.integers(width), rng.integers(height)
        n_dot_l = 2.0 * (i + 0.5) / width - 1.0
        curvature = kappa_max * (j + 0.5) / height
        expected = REFERENCES[geometry](profile, n_dot_l, curvature)
        worst = max(worst, float(np.max(np.abs(lut[j, i] - expected))))
    assert worst <= 1e-6


@pytest.mark.parametrize("name", PROFILES)
@pytest.mark.parametrize("geometry", ["ring", "sphere"])
def test_evaluate_matches_adaptive_quadrature_over_wide_curvatures(name, geometry):
    profile = dermis.profile(name)
    rng = np.random.default_rng(11)
    count = 20 if (name, geometry) == ("burley-hdrp", "ring") else 50
    n_dot_l = rng.uniform(-1.0, 1.0, count)
    n_dot_l[:10] = rng.uniform(-0.05, 0.05, 10)  # crowd the terminator, where the fast path switches
    curvature = np.exp(rng.uniform(np.log(2e-3), np.log(5.0), count))
    got = evaluate_preintegrated(profile, n_dot_l, curvature, geometry)
    expected = np.array([REFERENCES[geometry](profile, m, k) for m, k in zip(n_dot_l, curvature, strict=True)])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8)


@pytest.mark.parametrize("geometry", ["ring", "sphere"])
def test_other_profile_families_match_adaptive_quadrature(geometry):
    # Jensen et al.'s (2001) dipole has no fast path: it checks the general integrator on a kernel
    # that is neither a Gaussian sum nor Burley's.
    profile = dermis.profile("jensen-skin1")
    rng = np.random.default_rng(13)
    for _ in range(8):
        n_dot_l, curvature = rng.uniform(-1.0, 1.0), np.exp(rng.uniform(np.log(5e-3), np.log(3.0)))
        got = evaluate_preintegrated(profile, n_dot_l, curvature, geometry)
        np.testing.assert_allclose(got, REFERENCES[geometry](profile, n_dot_l, curvature), rtol=0, atol=1e-8)


def test_fast_path_is_continuous_where_a_lobe_changes_method():
    # The Gaussian fast path switches a lobe from its series to the terminator window at
    # k = r^2 / v = 64; D must not jump there.
    variance = dermis.profile("dEon2007").gaussians[0][2]
    switch = 1.0 / np.sqrt(64.0 * variance)
    n_dot_l = np.linspace(-1.0, 1.0, 41)
    for geometry in ("ring", "sphere"):
        below = evaluate_preintegrated("dEon2007", n_dot_l, switch * (1 + 1e-12), geometry)
        above = evaluate_preintegrated("dEon2007", n_dot_l, switch * (1 - 1e-12), geometry)
        np.testing.assert_allclose(below, above, rtol=0, atol=1e-10)


@pytest.mark.parametrize("name", PROFILES)
def test_penner_book_matches_its_printed_integral(name):
    profile = dermis.profile(name)
    scale = 1.0 / np.sqrt(1.414)
    for n_dot_l, curvature in [(-0.3, 0.5), (0.0, 0.3), (0.4, 1.0), (0.9, 0.1)]:
        got = evaluate_preintegrated(profile, n_dot_l, curvature, "penner-book")
        expected = ring_quad(profile, n_dot_l, curvature, half_range=np.pi / 2, chord_scale=scale)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8)


def test_penner_book_for_gaussians_is_variance_times_1414():
    variances, weights = dermis.profile("dEon2007").gaussians
    widened = dermis.profiles.GaussianSum(variances * 1.414, weights)

    def printed(n_dot_l, curvature):
        theta, radius = np.arccos(n_dot_l), 1.0 / curvature
        x = np.linspace(-np.pi / 2, np.pi / 2, 200001)
        kernel = widened.line_integrated(np.abs(2 * radius * np.sin(x / 2)))
        lit = np.maximum(np.cos(theta + x), 0.0)[:, None] * kernel
        return np.trapezoid(lit, x, axis=0) / np.trapezoid(kernel, x, axis=0)

    for n_dot_l, curvature in [(-0.2, 0.5), (0.3, 0.25)]:
        got = evaluate_preintegrated("dEon2007", n_dot_l, curvature, "penner-book")
        np.testing.assert_allclose(got, printed(n_dot_l, curvature), atol=1e-7)


# ----------------------------------------------------------------------------- physics
@pytest.mark.parametrize("name", PROFILES)
@pytest.mark.parametrize("geometry", ["ring", "sphere", "penner-book"])
def test_flat_limit_is_lambert(name, geometry):
    width = 64
    mu = 2.0 * (np.arange(width) + 0.5) / width - 1.0
    errors = []
    for kappa_max in (1e-2, 1e-3, 1e-4):
        lut = bake_preintegrated(name, width, 2, geometry, kappa_max)
        errors.append(np.max(np.abs(lut[0] - np.maximum(mu, 0.0)[:, None])))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-4
    exact = evaluate_preintegrated(name, mu, 0.0, geometry)
    np.testing.assert_array_equal(exact, np.repeat(np.maximum(mu, 0.0)[:, None], 3, axis=1))


@pytest.mark.parametrize("name", PROFILES)
@pytest.mark.parametrize("geometry", ["ring", "sphere", "penner-book"])
def test_non_decreasing_in_n_dot_l(name, geometry):
    lut = bake_preintegrated(name, 128, 16, geometry, kappa_max=2.0)
    assert np.all(np.diff(lut, axis=1) >= 0.0)
    assert np.all(lut >= 0.0) and np.all(lut <= 1.0)


def _composite_gauss(lo, hi, panels, order):
    nodes, weights = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(lo, hi, panels + 1)
    half = 0.5 * np.diff(edges)[:, None]
    x = (0.5 * (edges[1:] + edges[:-1]))[:, None] + half * nodes
    return x.ravel(), (half * weights).ravel()


@pytest.mark.parametrize("name", PROFILES)
@pytest.mark.parametrize("curvature", [0.05, 0.5, 2.0])
def test_sphere_conserves_energy(name, curvature):
    # Int_{-1}^{1} D dmu = Int sat(mu) dmu = 1/2: the sphere redistributes light, it does not lose it.
    mu, weight = _composite_gauss(-1.0, 1.0, 128, 8)
    d = evaluate_preintegrated(name, mu, curvature, "sphere")
    np.testing.assert_allclose(weight @ d, 0.5, atol=2e-8)


def test_ring_wraps_more_light_than_sphere_at_the_terminator():
    ring = evaluate_preintegrated("dEon2007", 0.0, 0.5, "ring")
    sphere = evaluate_preintegrated("dEon2007", 0.0, 0.5, "sphere")
    assert np.all(ring > sphere)


# ----------------------------------------------------------------------------- layout
def test_axes_are_texel_centres_with_row_zero_flattest():
    width, height, kappa_max = 8, 4, 0.5
    lut = bake_preintegrated("dEon2007", width, height, "ring", kappa_max)
    assert lut.shape == (height, width, 3) and lut.dtype == np.float32 and lut.flags.c_contiguous
    for j in range(height):
        for i in range(width):
            n_dot_l = 2.0 * (i + 0.5) / width - 1.0
            curvature = kappa_max * (j + 0.5) / height
            np.testing.assert_allclose(lut[j, i], ring_quad(dermis.profile("dEon2007"), n_dot_l, curvature), atol=1e-6)
    lambert = np.maximum(2.0 * (np.arange(width) + 0.5) / width - 1.0, 0.0)[:, None]
    deviation = np.abs(lut - lambert).max(axis=(1, 2))
    assert np.all(np.diff(deviation) > 0)  # row 0 is the lowest curvature


def test_ue4_is_luminance_minus_lambert():
    width, height = 32, 8
    grey = bake_preintegrated("dEon2007", width, height, "ue4")
    rgb = bake_preintegrated("dEon2007", width, height, "ring").astype(np.float64)
    assert grey.shape == (height, width, 1) and grey.dtype == np.float32
    mu = 2.0 * (np.arange(width) + 0.5) / width - 1.0
    luminance = rgb @ np.array([0.2126, 0.7152, 0.0722])
    np.testing.assert_allclose(grey[..., 0] + np.maximum(mu, 0.0), luminance, atol=1e-6)
    assert np.all(grey[:, mu < 0] >= 0.0)  # light wrapped onto the shadowed side
    assert np.all(grey[-1, mu > 0.9] < 0.0)  # curvature darkens the lit side


# ----------------------------------------------------------------------------- robustness
@pytest.mark.parametrize("geometry", ["ring", "sphere", "penner-book", "ue4"])
@pytest.mark.parametrize("kappa_max", [1e-300, 1e-12, 100.0])
def test_extreme_inputs_stay_finite(geometry, kappa_max):
    for name in PROFILES:
        lut = bake_preintegrated(name, 9, 3, geometry, kappa_max)
        assert np.all(np.isfinite(lut))
    wide = bake_preintegrated("dEon2007", 8192, 2, "ring" if geometry == "ue4" else geometry, kappa_max)
    assert np.all(np.isfinite(wide))
    assert bake_preintegrated("dEon2007", 1, 1, geometry, kappa_max).shape[:2] == (1, 1)


@pytest.mark.parametrize("kappa_max", [100.0 * (1 + 1e-12), 1e3, 1e300])
def test_curvature_beyond_the_accepted_range_is_refused(kappa_max):
    with pytest.raises(dermis.DermisError, match=r"kappa_max must be a finite number in \(0, 100\] 1/mm"):
        bake_preintegrated("dEon2007", 9, 3, "ring", kappa_max)


@pytest.mark.parametrize("name", PROFILES)
@pytest.mark.parametrize("geometry", ["ring", "sphere"])
def test_bakes_are_deterministic(name, geometry):
    first = bake_preintegrated(name, 40, 12, geometry)
    second = bake_preintegrated(name, 40, 12, geometry)
    assert first.tobytes() == second.tobytes()


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(width=0, height=8),
        dict(width=8193, height=8),
        dict(width=8, height=-1),
        dict(width=8.5, height=8),
        dict(width="64", height=8),
        dict(width=True, height=8),
        dict(width=8, height=8, kappa_max=0.0),
        dict(width=8, height=8, kappa_max=-1.0),
        dict(width=8, height=8, kappa_max=float("nan")),
        dict(width=8, height=8, kappa_max=float("inf")),
        dict(width=8, height=8, kappa_max="big"),
        dict(width=8, height=8, geometry="cube"),
    ],
)
def test_bad_bake_input_raises_dermis_error(kwargs):
    with pytest.raises(dermis.DermisError):
        bake_preintegrated("dEon2007", **kwargs)


def test_bad_evaluate_input_raises_dermis_error():
    for n_dot_l, curvature in [(1.5, 0.5), (float("nan"), 0.5), (0.0, -1.0), (0.0, float("inf")), ([0, 1], [1, 2, 3])]:
        with pytest.raises(dermis.DermisError):
            evaluate_preintegrated("dEon2007", n_dot_l, curvature)
    with pytest.raises(dermis.DermisError):
        evaluate_preintegrated("no-such-profile", 0.0, 0.5)


def test_evaluate_accepts_any_shape():
    out = evaluate_preintegrated("dEon2007", np.zeros((2, 3, 4)), 0.5, "sphere")
    assert out.shape == (2, 3, 4, 3) and out.dtype == np.float64
    assert evaluate_preintegrated("dEon2007", 0.2, 0.5, "ue4").shape == (1,)


@pytest.mark.parametrize(
    "name, geometry",
    [
        ("dEon2007", "ring"),
        ("dEon2007", "sphere"),
        ("dEon2007", "penner-book"),
        ("dEon2007", "ue4"),
        ("burley-hdrp", "ring"),
    ],
)
def test_grid_evaluation_equals_point_evaluation(name, geometry):
    rng = np.random.default_rng(11)
    # Unsorted N.L on both sides of the terminator, the ends, and flat to sharp curvatures.
    n_dot_l = np.concatenate([rng.uniform(-1.0, 1.0, 60), [-1.0, -1e-9, 0.0, 1e-9, 1.0]])
    curvature = np.concatenate([[0.0, 0.5], 10.0 ** rng.uniform(-5.0, 1.0, 12)])
    grid = evaluate_preintegrated_grid(name, n_dot_l, curvature, geometry)
    points = evaluate_preintegrated(name, n_dot_l[None, :], curvature[:, None], geometry)
    assert grid.shape == points.shape
    np.testing.assert_allclose(grid, points, rtol=0, atol=1e-13)


@pytest.mark.parametrize("name", PROFILES)
def test_grid_evaluation_matches_adaptive_quadrature(name):
    n_dot_l, curvature = np.array([-0.3, 0.05, 0.7]), np.array([0.05, 0.8])
    got = evaluate_preintegrated_grid(name, n_dot_l, curvature, "ring")
    profile = dermis.profile(name)
    for j, kappa in enumerate(curvature):
        for i, mu in enumerate(n_dot_l):
            np.testing.assert_allclose(got[j, i], ring_quad(profile, mu, kappa), rtol=0, atol=1e-8)


def test_bad_grid_input_raises_dermis_error():
    for n_dot_l, curvature in [(np.zeros((2, 2)), [0.5]), ([0.0], 0.5), ([1.5], [0.5]), ([0.0], [-1.0])]:
        with pytest.raises(dermis.DermisError):
            evaluate_preintegrated_grid("dEon2007", n_dot_l, curvature)


def test_public_names_resolve_lazily():
    assert dermis.bake_preintegrated is bake_preintegrated
    assert dermis.evaluate_preintegrated is evaluate_preintegrated
