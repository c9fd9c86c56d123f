"""Irradiance from SH: Lambert against brute-force cosine integration, directional-light numbers, windows."""

import numpy as np
import pytest
from scipy import integrate

from _tolerance import assert_sum_close
from dermis import DermisError
from dermis.sh import (
    DATA_LAMBERT_ZH,
    sh_basis,
    sh_convolve_zonal,
    sh_directional_light,
    sh_evaluate,
    sh_irradiance,
    sh_irradiance_zonal,
    sh_window,
)


def _sphere_rule(n_theta=64, n_phi=128):
    z, wz = np.polynomial.legendre.leggauss(n_theta)
    phi = 2 * np.pi * (np.arange(n_phi) + 0.5) / n_phi
    r = np.sqrt(1 - z**2)
    d = np.stack(
        [r[:, None] * np.cos(phi), r[:, None] * np.sin(phi), np.broadcast_to(z[:, None], (n_theta, n_phi))], -1
    )
    return d.reshape(-1, 3), (wz[:, None] * np.full(n_phi, 2 * np.pi / n_phi)).reshape(-1)


def test_lambert_zh_is_the_clamped_cosine_projection():
    c = np.sqrt((2 * np.arange(3) + 1) / (4 * np.pi))
    legendre = (lambda m: 1.0, lambda m: m, lambda m: 0.5 * (3 * m * m - 1))
    expected = [2 * np.pi * c[l] * integrate.quad(lambda m, l=l: m * legendre[l](m), 0, 1)[0] for l in range(3)]
    np.testing.assert_allclose(DATA_LAMBERT_ZH, expected, rtol=1e-14)
    np.testing.assert_allclose(DATA_LAMBERT_ZH, [0.886227, 1.023327, 0.495416], atol=5e-7)


def test_irradiance_of_band_limited_radiance_matches_cosine_integral():
    sh = np.random.default_rng(5).normal(size=(9, 3))
    d, w = _sphere_rule(400, 256)  # the clamped cosine has a kink: many nodes
    radiance = sh_evaluate(sh, d)
    normals = np.random.default_rng(6).normal(size=(5, 3))
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    brute = np.stack([(np.maximum(d @ n, 0) * w) @ radiance for n in normals])
    np.testing.assert_allclose(sh_irradiance(sh, normals), brute, atol=2e-4)


def test_directional_light_band2_numbers():
    light = np.array([0.0, 1.0, 0.0])
    sh = sh_directional_light(light)
    mu = np.linspace(-1, 1, 20001)
    normals = np.stack([np.sqrt(1 - mu**2), mu, np.zeros_like(mu)], -1)
    e = sh_irradiance(sh, normals)[:, 0]
    # exact: E(mu) = 1/4 + mu/2 + (5/16) P2(mu)
    np.testing.assert_allclose(e, 0.25 + 0.5 * mu + 5 / 16 * 0.5 * (3 * mu**2 - 1), atol=1e-14)
    assert e[-1] == pytest.approx(1.0625, abs=1e-14)
    assert e[10000] == pytest.approx(0.09375, abs=1e-14)
    assert e.min() == pytest.approx(-0.0396, abs=1e-4) and mu[e.argmin()] == pytest.approx(-8 / 15, abs=1e-3)


@pytest.mark.parametrize(
    "window, factors, peak, terminator, lowest",
    [
        ("hann", [1, 0.75, 0.25], 0.703125, 0.2109375, -0.046875),
        ("lanczos", [1, 0.826993, 0.413497], 0.792714, 0.185391, -0.034279),
    ],
)
def test_windows_remove_the_ripple(window, factors, peak, terminator, lowest):
    np.testing.assert_allclose(sh_window(window), factors, atol=1e-6)
    sh = sh_directional_light([0, 0, 1])
    mu = np.linspace(-1, 1, 2001)
    normals = np.stack([np.sqrt(1 - mu**2), np.zeros_like(mu), mu], -1)
    e = sh_irradiance(sh, normals, window=window)[:, 0]
    assert e[-1] == pytest.approx(peak, abs=1e-6)
    assert e[1000] == pytest.approx(terminator, abs=1e-6)
    assert e.min() == pytest.approx(lowest, abs=1e-6)
    assert np.all(np.diff(e) > 0)  # monotone: no rebound behind the object
    plain = sh_irradiance(sh, normals)[:, 0]
    assert not np.all(np.diff(plain) > 0)


def test_zonal_irradiance_with_lambert_zh_is_lambert():
    sh = np.random.default_rng(2).normal(size=(9, 3))
    n = np.random.default_rng(3).normal(size=(7, 3))
    # two orders of the same 9-term sums (E may come close to 0: judged against the terms, not E)
    lambert = DATA_LAMBERT_ZH * np.sqrt(4 * np.pi / np.array([1, 3, 5]))  # A_l = pi, 2 pi / 3, pi / 4
    terms = sh_basis(n)[:, :, None] * (sh * lambert[[0, 1, 1, 1, 2, 2, 2, 2, 2], None])
    assert_sum_close(
        sh_irradiance_zonal(sh, n, np.repeat(DATA_LAMBERT_ZH[:, None], 3, 1)), sh_irradiance(sh, n), terms, axis=1
    )


def test_zonal_irradiance_per_normal_broadcasts():
    sh = np.random.default_rng(2).normal(size=(9, 3))
    n = np.random.default_rng(3).normal(size=(4, 2, 3))
    zonal = np.random.default_rng(4).uniform(size=(4, 2, 3, 3))
    e = sh_irradiance_zonal(sh, n, zonal)
    assert e.shape == (4, 2, 3)
    for i in range(4):
        for j in range(2):
            # one normal, one transfer: the convolved coefficients evaluated at the normal
            np.testing.assert_allclose(e[i, j], sh_evaluate(sh_convolve_zonal(sh, zonal[i, j]), n[i, j]), rtol=1e-12)
    with pytest.raises(DermisError):
        sh_irradiance_zonal(sh, n, np.ones((4, 2, 3)))


def test_bad_windows_and_normals():
    with pytest.raises(DermisError, match="window"):
        sh_window("gauss")
    with pytest.raises(DermisError, match="window"):
        sh_window([1, 2])
    with pytest.raises(DermisError):
        sh_irradiance(np.zeros((9, 3)), [0, 0, 0])
