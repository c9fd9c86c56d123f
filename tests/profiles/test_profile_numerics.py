"""Every profile against adaptive quadrature, and the generic numerics against closed forms."""

import numpy as np
import pytest
from scipy.integrate import quad

import dermis
from dermis.profiles import Burley, GaussianSum, Profile, Tabulated

ANALYTIC = ["dEon2007", "burley-hdrp", "burley-ue4", "jensen-skin1", "jensen-skin2"]


def _tabulated() -> Tabulated:
    """A measured-looking table: a dipole sampled on an uneven grid, scaled to A < 1."""
    source = dermis.profile("jensen-skin2")
    radius = np.concatenate([[0.0], np.geomspace(0.02, 40.0, 60)])
    return Tabulated(radius, 0.9 * source.reflectance(radius), name="sampled-dipole")


def _all_profiles():
    return [dermis.profile(name) for name in ANALYTIC] + [_tabulated()]


def _radial_quad(item: Profile, channel: int, lo: float, hi: float) -> float:
    """Int_lo^hi 2 pi r R(r) dr by scipy quad, split at decades and at the profile's breakpoints."""
    cuts = np.unique(np.concatenate([[lo, hi], np.geomspace(1e-4, 1e3, 15), item.breakpoints()]))
    cuts = cuts[(cuts >= lo) & (cuts <= hi)]
    return sum(
        quad(lambda r: 2.0 * np.pi * r * item.reflectance(r)[channel], a, b, epsabs=0.0, epsrel=1e-12, limit=400)[0]
        for a, b in zip(cuts[:-1], cuts[1:], strict=True)
    )


def _line_quad(item: Profile, channel: int, c: float) -> float:
    """2 Int_0^inf R(sqrt(c^2 + y^2)) dy by scipy quad, split where the radius passes c times 2^k."""
    reach = float(np.max(item.support_radius(1e-15))) + c
    radii = np.concatenate([c * 2.0 ** np.arange(0, 60), item.breakpoints()])
    radii = radii[(radii >= c) & (radii <= reach)]
    cuts = np.unique(np.concatenate([[0.0], np.sqrt(radii**2 - c * c), [np.sqrt(reach**2 - c * c)]]))
    return 2.0 * sum(
        quad(lambda y: item.reflectance(np.hypot(c, y))[channel], a, b, epsabs=0.0, epsrel=1e-12, limit=400)[0]
        for a, b in zip(cuts[:-1], cuts[1:], strict=True)
    )


@pytest.mark.parametrize("item", _all_profiles(), ids=lambda p: p.name)
def test_plane_integral_is_total_reflectance(item):
    total = item.total_reflectance()
    reach = float(np.max(item.support_radius(1e-15)))
    for channel in range(3):
        assert _radial_quad(item, channel, 0.0, reach) == pytest.approx(total[channel], rel=1e-9)


@pytest.mark.parametrize("item", _all_profiles(), ids=lambda p: p.name)
def test_cdf_matches_quadrature(item):
    total = item.total_reflectance()
    for r in (0.01, 0.3, 1.0, 3.0):
        expected = [_radial_quad(item, ch, 0.0, r) / total[ch] for ch in range(3)]
        np.testing.assert_allclose(item.cdf(r), expected, rtol=1e-9, atol=1e-14)


@pytest.mark.parametrize("item", _all_profiles(), ids=lambda p: p.name)
def test_cdf_limits_and_monotone(item):
    assert np.all(item.cdf(0.0) == pytest.approx(0.0, abs=1e-15))
    np.testing.assert_allclose(item.cdf(np.max(item.support_radius(1e-12)) * 1.5), 1.0, atol=1e-11)
    values = item.cdf(np.linspace(0.0, 20.0, 400))
    assert np.all(np.diff(values, axis=0) >= -1e-15)


@pytest.mark.parametrize("item", _all_profiles(), ids=lambda p: p.name)
def test_inverse_cdf_round_trip(item):
    u = np.linspace(0.0, 0.999999, 41)
    radius = item.inverse_cdf(u)
    assert radius.shape == (41, 3)
    assert np.all(np.diff(radius, axis=0) > 0)
    recovered = np.stack([item.cdf(radius[:, ch])[:, ch] for ch in range(3)], axis=1)
    np.testing.assert_allclose(recovered, np.repeat(u[:, None], 3, axis=1), atol=1e-11)


@pytest.mark.parametrize("item", _all_profiles(), ids=lambda p: p.name)
def test_line_integral_matches_quadrature(item):
    for c in (0.005, 0.2, 1.5):
        expected = [_line_quad(item, ch, c) for ch in range(3)]
        np.testing.assert_allclose(item.line_integrated(c), expected, rtol=1e-9)


@pytest.mark.parametrize("item", _all_profiles(), ids=lambda p: p.name)
def test_support_radius_leaves_the_tolerance(item):
    for tolerance in (1e-3, 1e-9):
        radius = item.support_radius(tolerance)
        left = 1.0 - np.diagonal(item.cdf(radius))
        assert np.all(left <= tolerance * (1.0 + 1e-6))


@pytest.mark.parametrize("item", _all_profiles(), ids=lambda p: p.name)
def test_array_shapes(item):
    grid = np.linspace(0.1, 2.0, 12).reshape(3, 4)
    for method in (item.reflectance, item.line_integrated, item.cdf, item.transmittance, item.radial_density):
        assert method(grid).shape == (3, 4, 3)
        assert method(0.5).shape == (3,)
    assert item.inverse_cdf(np.full((2, 5), 0.3)).shape == (2, 5, 3)
    assert item.total_reflectance().shape == (3,)


# ------------------------------------------------------------------ generic numerics vs closed forms
NARROW_AND_WIDE = [
    dermis.profile("dEon2007"),
    GaussianSum([1e-4, 25.0], [[0.5, 0.2, 0.9], [0.5, 0.8, 0.1]], name="narrow-wide"),
]


@pytest.mark.parametrize("item", NARROW_AND_WIDE, ids=lambda p: p.name)
def test_generic_line_integral_matches_gaussian_closed_form(item):
    # The closed form is the sum of 1-D Gaussians exp(-c^2/2v)/sqrt(2 pi v), typed here again.
    # Out to 20 mm, deep into the tails (values down to 1e-290), where the integrand is narrow in u.
    c = np.geomspace(1e-4, 20.0, 160)
    v, w = item.gaussians
    expected = (np.exp(-(c[:, None] ** 2) / (2 * v)) / np.sqrt(2 * np.pi * v)) @ w
    keep = expected > 1e-290
    numeric = Profile.line_integrated(item, c)
    np.testing.assert_allclose(numeric[keep], expected[keep], rtol=1e-9)


@pytest.mark.parametrize("item", NARROW_AND_WIDE, ids=lambda p: p.name)
def test_generic_cdf_and_inverse_match_gaussian_closed_form(item):
    r = np.geomspace(1e-4, 10.0, 80)
    v, w = item.gaussians
    expected = (-np.expm1(-(r[:, None] ** 2) / (2 * v))) @ w / w.sum(axis=0)
    np.testing.assert_allclose(Profile.cdf(item, r), expected, rtol=1e-10, atol=1e-15)
    u = np.linspace(0.01, 0.99, 25)
    radius = Profile.inverse_cdf(item, u)
    recovered = np.stack([item.cdf(radius[:, ch])[:, ch] for ch in range(3)], axis=1)
    np.testing.assert_allclose(recovered, np.repeat(u[:, None], 3, axis=1), atol=1e-12)


@pytest.mark.parametrize("name", ["burley-hdrp", "burley-ue4", "jensen-skin1", "jensen-skin2"])
def test_generic_line_integral_matches_closed_forms(name):
    item = dermis.profile(name)
    c = np.geomspace(1e-3, 40.0, 80)
    np.testing.assert_allclose(Profile.line_integrated(item, c), item.line_integrated(c), rtol=1e-9)


@pytest.mark.parametrize("name", ["burley-hdrp", "jensen-skin1"])
def test_generic_cdf_and_inverse_match_closed_forms(name):
    item = dermis.profile(name)
    r = np.geomspace(1e-3, 30.0, 50)
    np.testing.assert_allclose(Profile.cdf(item, r), item.cdf(r), rtol=1e-10, atol=1e-15)
    u = np.linspace(0.001, 0.999, 30)
    np.testing.assert_allclose(Profile.inverse_cdf(item, u), item.inverse_cdf(u), rtol=1e-9)


@pytest.mark.parametrize("name", ["jensen-skin1", "burley-hdrp"])
def test_transmittance_is_the_light_beyond_the_thickness(name):
    item = dermis.profile(name)
    t = np.array([0.0, 0.5, 2.0, 6.0, 15.0])
    reach = float(np.max(item.support_radius(1e-30)))
    expected = [[_radial_quad(item, ch, ti, reach) for ch in range(3)] for ti in t]
    np.testing.assert_allclose(item.transmittance(t), expected, rtol=1e-9)
    # The generic default (summed from the far end of the table) agrees with the closed forms.
    np.testing.assert_allclose(Profile.transmittance(item, t), item.transmittance(t), rtol=1e-10)


def test_burley_closed_forms():
    item = Burley([0.8, 0.5, 0.3], [1.0, 0.4, 0.2])
    d, a = item.shape_distance, item.albedo
    # Transmission through t: (A/4)(e^{-t/d} + 3 e^{-t/3d}) equals A (1 - CDF(t)) (Christensen & Burley 2015).
    t = np.array([0.0, 0.3, 1.7])
    expected = a / 4 * (np.exp(-t[:, None] / d) + 3 * np.exp(-t[:, None] / (3 * d)))
    np.testing.assert_allclose(item.transmittance(t), expected, rtol=1e-14)
    np.testing.assert_allclose(item.transmittance(t), a * (1 - item.cdf(t)), rtol=1e-12)
    # The inverse CDF in closed form inverts the CDF.
    u = np.linspace(0.0, 0.9999, 50)
    radius = item.inverse_cdf(u)
    recovered = np.stack([item.cdf(radius[:, ch])[:, ch] for ch in range(3)], axis=1)
    np.testing.assert_allclose(recovered, np.repeat(u[:, None], 3, axis=1), atol=1e-12)
    # The published shape, typed again: R(r) = A (e^{-r/d} + e^{-r/3d}) / (8 pi d r).
    r = 0.37
    np.testing.assert_allclose(item.reflectance(r), a * (np.exp(-r / d) + np.exp(-r / (3 * d))) / (8 * np.pi * d * r))


def test_burley_fits_of_the_scale():
    from dermis.profiles.burley import SCALING_FITS

    # At A = 0.8 the cubic and square terms vanish; at A = 0.33 the quartic one does.
    assert SCALING_FITS["searchlight-diffuse-mfp"](0.8) == pytest.approx(1.05)
    assert SCALING_FITS["diffuse-transmission-diffuse-mfp"](0.8) == pytest.approx(1.1)
    assert SCALING_FITS["searchlight-volume-mfp"](0.33) == pytest.approx(3.5)
    item = Burley.from_mean_free_path(0.8, 2.1, fit="searchlight-diffuse-mfp")
    np.testing.assert_allclose(item.shape_distance, 2.1 / 1.05)


def test_gaussian_transmittance_is_jimenez_form():
    item = dermis.profile("dEon2007")
    v, w = item.gaussians
    np.testing.assert_allclose(item.transmittance(0.8), np.exp(-0.64 / v) @ w)


@pytest.mark.parametrize(
    "build",
    [
        lambda: GaussianSum([-1.0, 1.0], np.ones((2, 3))),
        lambda: GaussianSum([1.0], [[-0.1, 0.5, 0.5]]),
        lambda: GaussianSum([1.0, 2.0], np.ones((3, 3))),
        lambda: GaussianSum([np.nan], np.ones((1, 3))),
        lambda: Burley(1.2, 1.0),
        lambda: Burley(0.0, 1.0),
        lambda: Burley(0.5, -1.0),
        lambda: Burley.from_mean_free_path(0.5, 1.0, fit="nonsense"),
        lambda: Burley.from_mean_free_path(0.5, 0.0),
        lambda: Burley("pale", 1.0),
        lambda: Burley(0.5, [1.0, 2.0]),
        lambda: GaussianSum(["a"], np.ones((1, 3))),
        lambda: GaussianSum([1.0], [[1.0, "x", 1.0]]),
    ],
)
def test_invalid_parameters_raise(build):
    with pytest.raises(dermis.DermisError):
        build()


@pytest.mark.parametrize("name", ANALYTIC)
@pytest.mark.parametrize("tolerance", [0.0, 1.0, -1e-3, float("nan"), "small"])
def test_support_radius_rejects_bad_tolerance(name, tolerance):
    with pytest.raises(dermis.DermisError, match="tolerance"):
        dermis.profile(name).support_radius(tolerance)


class _Exponential(Profile):
    """A user's profile with only the required methods: R(r) = A e^{-r/d} / (2 pi d^2)."""

    kind = "exponential-test"

    def __init__(self, albedo, distance):
        self.albedo, self.distance = np.asarray(albedo, float), np.asarray(distance, float)

    def reflectance(self, r):
        r = np.asarray(r, float)[..., None]
        return self.albedo * np.exp(-r / self.distance) / (2 * np.pi * self.distance**2)

    def total_reflectance(self):
        return self.albedo.copy()

    def support_radius(self, tolerance=1e-9):
        # (1 + x) e^{-x} <= e^{-x/2} 2/e^{...}: x = 2 ln(2/tol) is safely past the tolerance.
        return 2.0 * np.log(2.0 / tolerance) * self.distance

    def to_dict(self):
        return {"kind": self.kind}


def test_generic_numerics_on_a_user_profile():
    from scipy.special import k1

    item = _Exponential([0.9, 0.6, 0.3], [1.2, 0.35, 0.05])
    d, a = item.distance, item.albedo
    r = np.geomspace(1e-3, 5.0, 40)[:, None]
    # CDF of the exponential disc: 1 - (1 + r/d) e^{-r/d}.
    np.testing.assert_allclose(item.cdf(r[:, 0]), 1 - (1 + r / d) * np.exp(-r / d), rtol=1e-10, atol=1e-15)
    # Line integral: Int e^{-sqrt(c^2 + y^2)/d} dy = 2 c K1(c/d).
    c = r
    expected = a * 2 * c * k1(c / d) / (2 * np.pi * d**2)
    np.testing.assert_allclose(item.line_integrated(c[:, 0]), expected, rtol=1e-9)
    u = np.linspace(0.0, 0.9999, 30)
    radius = item.inverse_cdf(u)
    np.testing.assert_allclose(1 - (1 + radius / d) * np.exp(-radius / d), np.repeat(u[:, None], 3, axis=1), atol=1e-12)
    t = np.array([0.0, 1.0, 3.0])[:, None]
    np.testing.assert_allclose(item.transmittance(t[:, 0]), a * (1 + t / d) * np.exp(-t / d), rtol=1e-10)
