"""Penumbra LUT: agreement with adaptive quadrature, its two limits, monotonicity, layout, input checks."""

import numpy as np
import pytest
from scipy.integrate import quad

import dermis
from dermis.bake.penumbra import bake_penumbra, evaluate_penumbra, sharpened_penumbra

PROFILES = ["dEon2007", "burley-hdrp"]


def smoothstep_penumbra(t, sharpening):
    """FaceWorks' sharpened penumbra, written from its definition."""
    x = min(max((t - 0.5) * sharpening + 0.5, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


def penumbra_quad(profile, position, inverse_width, channel, sharpening=10.0):
    """Int P'(p + a/w) K(|a|) da / Int K(|a|) da with K the line-integrated profile."""
    extent = float(np.max(profile.support_radius(1e-13)))
    start = (0.5 - 0.5 / sharpening - position) / inverse_width
    end = start + 1.0 / (sharpening * inverse_width)

    def kernel(a):
        return profile.line_integrated(abs(a))[channel]

    options = dict(epsabs=1e-13, epsrel=1e-11, limit=500)
    total = 2.0 * quad(kernel, 0.0, extent, **options)[0]

    def ramp(a):
        return smoothstep_penumbra(position + a * inverse_width, sharpening) * kernel(a)

    parts = [x for x in (0.0, start, end) if -extent < x < extent]
    edges = sorted({-extent, extent, *parts})
    lit = sum(quad(ramp, lo, hi, **options)[0] for lo, hi in zip(edges[:-1], edges[1:], strict=True))
    return lit / total


@pytest.mark.parametrize("name", PROFILES)
def test_matches_adaptive_quadrature(name):
    profile = dermis.profile(name)
    rng = np.random.default_rng(3)
    for _ in range(12):
        position, inverse_width = rng.uniform(), np.exp(rng.uniform(np.log(1e-2), np.log(5.0)))
        sharpening = rng.choice([1.0, 4.0, 10.0, 40.0])
        got = evaluate_penumbra(profile, position, inverse_width, sharpening)
        expected = [penumbra_quad(profile, position, inverse_width, c, sharpening) for c in range(3)]
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_baked_texels_sit_at_documented_axes():
    width, height, top = 16, 8, 2.0
    lut = bake_penumbra("dEon2007", width, height, max_inverse_width=top)
    assert lut.shape == (height, width, 3) and lut.dtype == np.float32
    profile = dermis.profile("dEon2007")
    for j, i in [(0, 0), (3, 7), (7, 15), (5, 9)]:
        position, inverse_width = (i + 0.5) / width, top * (j + 0.5) / height
        expected = [penumbra_quad(profile, position, inverse_width, c) for c in range(3)]
        np.testing.assert_allclose(lut[j, i], expected, atol=1e-6)


@pytest.mark.parametrize("name", PROFILES)
def test_wide_penumbra_gives_the_sharpened_step(name):
    # 1/w -> 0: the penumbra is far wider than the scattering, so S -> P'(p).
    p = (np.arange(64) + 0.5) / 64
    step = np.array([smoothstep_penumbra(t, 10.0) for t in p])[:, None]
    errors = [np.abs(evaluate_penumbra(name, p, q) - step).max() for q in (1e-2, 1e-3, 1e-4)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-3


@pytest.mark.parametrize("name", PROFILES)
def test_narrow_penumbra_is_all_scattering(name):
    # 1/w -> infinity: the shadow edge is hard next to the scattering radius, so across the whole
    # penumbra S tends to the fraction of the kernel on the lit side of the edge, 1/2.
    p = (np.arange(16) + 0.5) / 16
    s = evaluate_penumbra(name, p, 1e5)
    np.testing.assert_allclose(s, 0.5, atol=2e-3)


@pytest.mark.parametrize("name", PROFILES)
def test_monotone_in_position_and_bounded(name):
    lut = bake_penumbra(name, 128, 32)
    assert np.all(np.diff(lut, axis=1) >= 0.0)
    assert lut.min() >= 0.0 and lut.max() <= 1.0
    p = np.linspace(-0.2, 1.2, 301)
    s = evaluate_penumbra(name, p, 0.7)
    assert np.all(np.diff(s, axis=0) >= -1e-12)


def test_red_spreads_furthest_into_the_shadow():
    s = evaluate_penumbra("dEon2007", 0.3, 1.0)
    assert s[0] > s[1] and s[0] > s[2]


def test_symmetry_about_the_penumbra_middle():
    # K is even and P'(1/2 + t) = 1 - P'(1/2 - t), so S(1 - p) = 1 - S(p).
    p = np.linspace(0.0, 1.0, 21)
    s = evaluate_penumbra("burley-hdrp", p, 0.8, 6.0)
    np.testing.assert_allclose(s + s[::-1], 1.0, atol=1e-10)


def test_sharpened_penumbra_definition():
    t = np.array([0.0, 0.45, 0.5, 0.55, 1.0])
    np.testing.assert_allclose(sharpened_penumbra(t, 10.0), [0.0, 0.0, 0.5, 1.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(sharpened_penumbra(0.475, 10.0), smoothstep_penumbra(0.475, 10.0))


@pytest.mark.parametrize("name", PROFILES)
def test_extreme_inputs_stay_finite(name):
    for top in (1e-300, 1e-6, 1e6):
        for sharpening in (1.0, 1000.0):
            lut = bake_penumbra(name, 9, 3, top, sharpening)
            assert np.all(np.isfinite(lut)) and lut.min() >= 0.0 and lut.max() <= 1.0


def test_deterministic():
    assert bake_penumbra("dEon2007", 32, 8).tobytes() == bake_penumbra("dEon2007", 32, 8).tobytes()


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(width=0, height=4),
        dict(width=4, height=8193),
        dict(width=4, height=4, max_inverse_width=0.0),
        dict(width=4, height=4, max_inverse_width=float("nan")),
        dict(width=4, height=4, max_inverse_width=1e7),
        dict(width=4, height=4, sharpening=0.5),
        dict(width=4, height=4, sharpening=1e4),
        dict(width=4, height=4, sharpening="sharp"),
    ],
)
def test_bad_input_raises_dermis_error(kwargs):
    with pytest.raises(dermis.DermisError):
        bake_penumbra("dEon2007", **kwargs)


def test_bad_points_raise_dermis_error():
    with pytest.raises(dermis.DermisError):
        evaluate_penumbra("dEon2007", 0.5, -1.0)
    with pytest.raises(dermis.DermisError):
        evaluate_penumbra("dEon2007", float("nan"), 1.0)


def test_public_names_resolve_lazily():
    assert dermis.bake_penumbra is bake_penumbra
    assert dermis.evaluate_penumbra is evaluate_penumbra
