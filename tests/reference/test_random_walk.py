"""The volumetric random walk: Chiang et al.'s conversion, energy, symmetry, 1/sqrt(N) noise."""

import numpy as np
import pytest
from scipy import integrate

import dermis
from _tolerance import assert_sum_close
from dermis.errors import DermisError
from dermis.reference.chiang2016 import (
    Medium,
    equivalent_burley,
    medium_from_burley_Chiang2016,
    medium_from_profile,
    single_scattering_albedo_Chiang2016,
)
from dermis.reference.ground_truth import random_walk_image
from dermis.reference.random_walk import random_walk_sphere
from dermis.reference.view import light_direction

# A cheap medium: a few collisions per photon.
CHEAP = Medium(sigma_s=[1.0, 2.0, 4.0], sigma_a=[0.3, 0.3, 0.3])


def test_chiang_conversion_at_known_points():
    # By hand: A = 0.5 gives the exponent -5.09406 (0.5) + 2.61188 (0.25) - 4.31805 (0.125)
    # = -2.43381625, alpha = 1 - exp(-2.43381625) = 0.912298498; s = 1.9 - 0.5 + 3.5 (0.09) = 1.715.
    assert single_scattering_albedo_Chiang2016(0.5) == pytest.approx(0.9122984977, abs=1e-9)
    medium = medium_from_burley_Chiang2016([0.5, 0.91058, 0.5], [2.0, 1.0, 1.0])
    # sigma_t = 1 / (d s): d = 2 mm, s = 1.715 -> 0.29154519 / mm.
    assert medium.sigma_t[0] == pytest.approx(0.2915451895, rel=1e-9)
    # A = 0.91058 (UE4's red skin albedo): alpha = 1 - exp(-5.733076423) = 0.996762897, s = 1.0322178.
    assert medium.single_scattering_albedo[1] == pytest.approx(0.9967628968, abs=1e-9)
    assert medium.sigma_t[1] == pytest.approx(1.0 / 1.0322177774, rel=1e-9)
    assert medium.sigma_s[2] == pytest.approx(0.9122984977 / 1.715, rel=1e-9)


def test_equivalent_burley_matches_mean_exit_distance():
    # A Gaussian's mean exit radius is sigma sqrt(pi / 2) (Rayleigh); Burley's is 2.5 d.
    gaussian = dermis.profiles.GaussianSum([0.5], [0.8])
    burley = equivalent_burley(gaussian)
    assert burley.albedo == pytest.approx([0.8] * 3)
    assert burley.shape_distance == pytest.approx([np.sqrt(0.5) * np.sqrt(np.pi / 2.0) / 2.5] * 3, rel=1e-8)
    hdrp = dermis.profile("burley-hdrp")
    assert equivalent_burley(hdrp) is hdrp


def _fresnel(cos_i, eta):
    sin_t = np.sqrt(max(0.0, 1.0 - cos_i**2)) / eta
    cos_t = np.sqrt(1.0 - sin_t**2)
    r_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
    r_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
    return 0.5 * (r_s**2 + r_p**2)


def test_no_absorption_everything_that_enters_exits():
    photons = 40_000
    result = random_walk_sphere(Medium(sigma_s=[1.0, 3.0, 0.5], sigma_a=0.0), 2.0, photons=photons, seed=5)
    stats = result.stats
    assert np.all(stats["absorbed"] == 0) and np.all(stats["lost"] == 0)
    assert np.array_equal(stats["exited"], stats["entered"])
    assert np.array_equal(stats["reflected"] + stats["entered"], stats["photons"])
    assert np.array_equal(result.counts.sum(axis=0), stats["exited"])
    # Energy: the binned exitance integrates to the power that entered.
    areas = 2.0 * np.pi * 4.0 * -np.diff(np.cos(result.theta_edges))
    # the binning is exact, so the two agree to the rounding of the sum over bins
    terms = areas[:, None] * result.exitance
    assert_sum_close(terms.sum(axis=0), np.pi * 4.0 * stats["entered"] / photons, terms, axis=0)
    terms = areas[:, None] * result.normalised
    assert_sum_close(terms.sum(axis=0), np.pi * 4.0, terms, axis=0)
    # Specular share at entry: 2 Int_0^1 F(mu) mu dmu for light spread uniformly over the disc.
    expected, _ = integrate.quad(lambda mu: 2.0 * mu * _fresnel(mu, 1.4), 0.0, 1.0)
    share = stats["reflected"] / photons
    sigma = np.sqrt(expected * (1.0 - expected) / photons)
    assert np.all(np.abs(share - expected) < 5.0 * sigma)


def test_symmetric_about_the_light_axis():
    photons = 60_000
    result = random_walk_sphere(CHEAP, 1.5, photons=photons, seed=2)
    sectors = result.azimuth_counts  # (8, 3)
    expected = sectors.sum(axis=0) / sectors.shape[0]
    chi2 = ((sectors - expected) ** 2 / expected).sum(axis=0)
    assert np.all(chi2 < 26.0)  # 7 degrees of freedom: P(chi2 > 26) < 0.001
    image, _ = random_walk_image(CHEAP, 1.5, light_direction(30.0), 24, result=result)
    assert np.array_equal(image, image[::-1])  # mirror y -> -y keeps the light


def test_deterministic_for_a_seed():
    a = random_walk_sphere(CHEAP, 1.0, photons=5000, seed=11)
    b = random_walk_sphere(CHEAP, 1.0, photons=5000, seed=11)
    c = random_walk_sphere(CHEAP, 1.0, photons=5000, seed=12)
    assert np.array_equal(a.counts, b.counts)
    assert not np.array_equal(a.counts, c.counts)


def test_noise_falls_as_one_over_sqrt_n():
    bins, seeds = 16, 8

    def spread(photons):
        runs = [random_walk_sphere(CHEAP, 1.0, photons=photons, seed=seed, bins=bins) for seed in range(seeds)]
        values = np.stack([run.exitance for run in runs])  # (seeds, bins, 3)
        reported = np.mean([run.stderr for run in runs], axis=0)
        lit = values.mean(axis=0) > 0.05 * values.mean()
        observed = values.std(axis=0, ddof=1)
        return np.sqrt(np.mean(observed[lit] ** 2)), np.sqrt(np.mean(reported[lit] ** 2))

    observed_small, reported_small = spread(4_000)
    observed_large, reported_large = spread(64_000)
    # 16 x the photons: 4 x less noise (a spread over 8 seeds and 48 bins is good to about 10 %).
    assert 3.0 < observed_small / observed_large < 5.3
    assert reported_small / reported_large == pytest.approx(4.0, rel=0.05)
    # The reported standard error is the observed one.
    assert 0.75 < observed_large / reported_large < 1.33


def test_skin_walk_runs_and_matches_diffusion_roughly_on_the_lit_side():
    # Not equal (the walk has Fresnel entry and volumetric transport), but the same physics:
    # both normalised answers integrate to the incident power and agree at 45 degrees within 15 %.
    result = random_walk_sphere("burley-ue4", 10.0, photons=20_000, seed=0, bins=32)
    from dermis.reference.sphere_quadrature import sphere_table

    table = sphere_table("burley-ue4", 10.0)
    value, error = result.evaluate(np.cos(np.radians(45.0)))
    assert np.all(np.abs(value - table(np.cos(np.radians(45.0)))) < 0.15 + 3.0 * error)


def test_medium_from_profile_is_that_of_the_equivalent_burley():
    medium = medium_from_profile("dEon2007")
    burley = equivalent_burley("dEon2007")
    direct = medium_from_burley_Chiang2016(burley.albedo, burley.shape_distance)
    assert medium.sigma_t == pytest.approx(direct.sigma_t)
    assert medium.eta == 1.4


def test_rejects_bad_input():
    with pytest.raises(DermisError):
        Medium(sigma_s=-1.0, sigma_a=0.1)
    with pytest.raises(DermisError):
        Medium(sigma_s=1.0, sigma_a=0.1, eta=0.5)
    with pytest.raises(DermisError):
        random_walk_sphere(CHEAP, 0.0)
    with pytest.raises(DermisError):
        random_walk_sphere(CHEAP, 1.0, photons=10)
    with pytest.raises(DermisError):
        random_walk_sphere(CHEAP, 1.0, bins=2)
    with pytest.raises(DermisError):
        random_walk_sphere(42, 1.0)


def test_ball_jumps_give_the_plain_walk_answer():
    # High albedo, a sphere 12 mean free paths across: most collisions are deep enough to jump.
    medium = Medium(sigma_s=[0.995, 0.98, 0.9], sigma_a=[0.005, 0.02, 0.1])
    plain = random_walk_sphere(medium, 12.0, photons=40_000, seed=1, bins=12, accelerate=False)
    fast = random_walk_sphere(medium, 12.0, photons=40_000, seed=2, bins=12, accelerate=True)
    lit = plain.counts > 50
    z = (fast.exitance - plain.exitance)[lit] / np.hypot(fast.stderr, plain.stderr)[lit]
    assert np.sqrt(np.mean(z**2)) < 1.6 and np.abs(z).max() < 4.5
    sigma = np.sqrt(plain.reflectance * (1.0 - plain.reflectance) / 40_000)
    assert np.all(np.abs(fast.reflectance - plain.reflectance) < 4.5 * np.sqrt(2.0) * sigma)


def test_purely_absorbing_index_matched_sphere_is_analytic():
    # No scattering, eta = 1: a photon at impact parameter b crosses straight through the chord
    # 2 rho mu (mu = sqrt(1 - b^2 / rho^2)) and leaves at cos(theta) = -mu with probability
    # exp(-2 sigma_a rho mu); light uniform on the disc has density 2 mu dmu.
    radius, photons, bins = 2.0, 60_000, 16
    sigma_a = np.array([0.1, 0.5, 1.0])
    result = random_walk_sphere(
        Medium(sigma_s=0.0, sigma_a=sigma_a, eta=1.0), radius, photons=photons, seed=4, bins=bins
    )
    assert np.all(result.stats["reflected"] == 0)
    edges = result.theta_edges
    for channel, absorption in enumerate(sigma_a):

        def density(mu, absorption=absorption):
            return 2.0 * mu * np.exp(-2.0 * absorption * radius * mu)

        expected = np.array(
            [
                integrate.quad(density, max(0.0, -np.cos(lo)), max(0.0, -np.cos(hi)))[0]
                for lo, hi in zip(edges[:-1], edges[1:], strict=True)
            ]
        )
        counts = result.counts[:, channel]
        assert np.all(counts[: bins // 2] == 0)  # nothing leaves on the lit side
        z = (counts - photons * expected)[bins // 2 :] / np.sqrt(photons * expected[bins // 2 :])
        assert np.abs(z).max() < 4.5
        total = integrate.quad(density, 0.0, 1.0)[0]
        assert abs(result.reflectance[channel] - total) < 4.5 * np.sqrt(total * (1 - total) / photons)
