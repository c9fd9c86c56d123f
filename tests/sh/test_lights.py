"""Analytic lights: cone (sphere/disc) zonal coefficients against quadrature, limits."""

import numpy as np
import pytest
from scipy import integrate

from dermis import DermisError
from dermis.sh import (
    sh_cone_light,
    sh_directional_light,
    sh_irradiance,
    sh_project,
    sh_sphere_light,
    zh_cone,
)
from dermis.sh.projection import equirect_directions, equirect_solid_angles

C = np.sqrt((2 * np.arange(3) + 1) / (4 * np.pi))
LEGENDRE = (lambda m: 1.0, lambda m: m, lambda m: 0.5 * (3 * m * m - 1))


@pytest.mark.parametrize("alpha", [1e-3, 0.2, 1.0, 2.0, np.pi])
def test_cone_zh_matches_quadrature(alpha):
    expected = [2 * np.pi * C[l] * integrate.quad(LEGENDRE[l], np.cos(alpha), 1, epsabs=1e-13)[0] for l in range(3)]
    np.testing.assert_allclose(zh_cone(cos_half_angle=np.cos(alpha)), expected, rtol=1e-9, atol=1e-15)
    omega = 2 * np.pi * (1 - np.cos(alpha))
    np.testing.assert_allclose(zh_cone(solid_angle=omega), expected, rtol=1e-9, atol=1e-15)


def test_tiny_cone_becomes_the_directional_light():
    direction = np.array([0.2, 0.9, -0.4])
    omega = 1e-8
    cone = sh_cone_light(direction, radiance=1 / omega, solid_angle=omega)
    np.testing.assert_allclose(cone, sh_directional_light(direction), rtol=1e-7, atol=1e-12)


def test_cone_light_matches_a_rendered_equirect():
    direction = np.array([0.0, 0.6, -0.8])
    alpha = 0.5
    h = 512
    d = equirect_directions(h, 2 * h)
    env = (d @ direction > np.cos(alpha)).astype(float)[..., None] * np.array([1.0, 2.0, 3.0])
    projected = sh_project(env)
    analytic = sh_cone_light(direction, [1.0, 2.0, 3.0], half_angle=alpha)
    np.testing.assert_allclose(projected, analytic, atol=3e-3)  # texel staircase at the cone's edge
    assert (env[..., 0] * equirect_solid_angles(h, 2 * h)).sum() == pytest.approx(
        2 * np.pi * (1 - np.cos(alpha)), rel=5e-3
    )


def test_sphere_light_geometry():
    centre = np.array([0.0, 0.0, -10.0])
    sphere = sh_sphere_light(centre, 2.0, radiance=3.0)
    cone = sh_cone_light(centre, 3.0, half_angle=np.arcsin(0.2))
    np.testing.assert_allclose(sphere, cone, rtol=1e-12, atol=1e-15)
    # a small far sphere acts as a directional light of irradiance L pi sin^2(alpha): band-2
    # Lambert then gives 1.0625 times that facing it
    far = sh_sphere_light(centre, 0.01, radiance=1.0)
    e = sh_irradiance(far, [0, 0, -1])[0]
    assert e == pytest.approx(np.pi * 0.001**2 * 1.0625, rel=1e-5)


def test_bad_lights():
    with pytest.raises(DermisError):
        zh_cone()
    with pytest.raises(DermisError):
        zh_cone(solid_angle=-1)
    with pytest.raises(DermisError):
        sh_cone_light([0, 1, 0], half_angle=4.0)
    with pytest.raises(DermisError):
        sh_sphere_light([0, 0, 1], 2.0)
    with pytest.raises(DermisError):
        sh_directional_light([0, 0, 0])
    with pytest.raises(DermisError):
        sh_directional_light([0, 0, 1], irradiance=[1, 2])
