"""Equirect and cube projection: solid angles, orientation, recovery of band-limited environments."""

import numpy as np
import pytest

from _tolerance import assert_sum_close
from dermis import DermisError
from dermis.sh import (
    cubemap_directions,
    cubemap_solid_angles,
    equirect_directions,
    equirect_solid_angles,
    sh_irradiance,
    sh_project,
    sh_render_cubemap,
    sh_render_equirect,
)
from dermis.sh.basis import sh_basis
from dermis.sh.projection import cubemap_band_limited_weights, equirect_band_limited_weights

RANDOM_SH = np.random.default_rng(42).normal(size=(9, 3))


def _projection_terms(env, weights, directions):
    """The texel terms L * weight * Y_lm whose sum over texels (axis 0) sh_project returns, (texels, 9, 3)."""
    basis = sh_basis(np.asarray(directions).reshape(-1, 3))
    return basis[:, :, None] * (np.asarray(env).reshape(-1, 3) * np.asarray(weights).reshape(-1, 1))[:, None, :]


def test_equirect_solid_angles_are_exact_bands():
    h, w = 9, 20
    omega = equirect_solid_angles(h, w)
    assert_sum_close(omega.sum(), 4 * np.pi, omega)
    theta = np.pi * np.arange(h + 1) / h
    # the expected value is itself a two-term cancellation, cos(theta_0) - cos(theta_1)
    edges = (2 * np.pi / w) * np.stack([np.cos(theta[:-1]), -np.cos(theta[1:])])
    assert_sum_close(omega[:, 0], edges.sum(axis=0), edges, axis=0)


def test_equirect_axes_are_y_up_and_centre_minus_z():
    d = equirect_directions(4, 8)
    assert d[0, 0, 1] > 0.9 and d[-1, 0, 1] < -0.9  # row 0 is near +Y
    mid = equirect_directions(1, 4)[0]  # centres at u = 1/8, 3/8, 5/8, 7/8 on the equator
    np.testing.assert_allclose(mid[1] + mid[2], [0, 0, -np.sqrt(2)], atol=1e-12)  # around u = 0.5: -Z
    assert mid[3, 0] > 0.5 and mid[0, 0] < -0.5  # right of centre is +X, left is -X


def test_cubemap_solid_angles_sum_to_4pi_and_match_subdivision():
    omega = cubemap_solid_angles(8)
    assert_sum_close(omega.sum(), 4 * np.pi, omega)
    # brute force for the corner texel: integrate dA / (x^2 + y^2 + 1)^(3/2) over it
    n = 400
    t = -1 + (np.arange(n) + 0.5) / n * (2 / 8)
    x, y = np.meshgrid(t, t)
    brute = np.sum((2 / 8 / n) ** 2 / (x * x + y * y + 1) ** 1.5)
    assert omega[0, 0, 0] == pytest.approx(brute, rel=1e-5)


def test_cubemap_faces_follow_opengl_table():
    d = cubemap_directions(2)
    # face centres, OpenGL order +X, -X, +Y, -Y, +Z, -Z
    centres = d.mean(axis=(1, 2))
    centres /= np.linalg.norm(centres, axis=-1, keepdims=True)
    np.testing.assert_allclose(
        centres, [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], atol=1e-12
    )
    # +X face: s grows towards -Z, t grows towards -Y (OpenGL 4.6 table 8.19)
    assert d[0, 0, 1, 2] < d[0, 0, 0, 2] and d[0, 1, 0, 1] < d[0, 0, 0, 1]
    # +Y face: s grows towards +X, t towards +Z
    assert d[2, 0, 1, 0] > d[2, 0, 0, 0] and d[2, 1, 0, 2] > d[2, 0, 0, 2]
    # -Z face: s grows towards -X
    assert d[5, 0, 1, 0] < d[5, 0, 0, 0]


def test_band_limited_equirect_is_recovered_with_second_order_error():
    errors = []
    for h in (64, 128, 256):
        errors.append(np.abs(sh_project(sh_render_equirect(RANDOM_SH, h, 2 * h)) - RANDOM_SH).max())
    assert errors[-1] < 1e-4
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 4.0, rtol=0.05)  # midpoint rule in theta: O(1/H^2)


def test_band_limited_cubemap_is_recovered():
    errors = [np.abs(sh_project(sh_render_cubemap(RANDOM_SH, n)) - RANDOM_SH).max() for n in (32, 64)]
    assert errors[1] < 1e-4
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.1)


def test_constant_environment_gives_irradiance_pi():
    normals = np.random.default_rng(1).normal(size=(50, 3))
    for env in (np.ones((256, 512, 3)), np.ones((6, 64, 64, 3))):
        np.testing.assert_allclose(sh_irradiance(sh_project(env), normals), np.pi, rtol=1e-4)
    env = np.ones((256, 512, 3))
    terms = _projection_terms(env, equirect_solid_angles(256, 512), equirect_directions(256, 512))
    # exact solid angles sum to 4 pi, so L_00 = 4 pi Y_00 = 2 sqrt(pi) to rounding
    assert_sum_close(sh_project(env)[0], 2 * np.sqrt(np.pi), terms[:, 0], axis=0)


def test_channels_and_alpha():
    grey = sh_project(np.full((32, 64), 2.0))
    rgba = sh_project(np.concatenate([np.full((32, 64, 3), 2.0), np.zeros((32, 64, 1))], axis=-1))
    np.testing.assert_allclose(grey, rgba)
    assert grey.shape == (9, 3)


def test_bad_environments_are_rejected():
    with pytest.raises(DermisError, match="NaN"):
        sh_project(np.full((8, 16, 3), np.nan))
    with pytest.raises(DermisError, match="shape"):
        sh_project(np.ones((8, 4, 3)))
    with pytest.raises(DermisError, match="shape"):
        sh_project(np.ones((5, 8, 8, 3)))


@pytest.mark.parametrize("height", [5, 12, 100])
def test_band_limited_quadrature_recovers_coefficients_to_rounding(height):
    env = sh_render_equirect(RANDOM_SH, height, 2 * height + 1)
    weights = equirect_band_limited_weights(height, 2 * height + 1)
    terms = _projection_terms(env, weights, equirect_directions(height, 2 * height + 1))
    assert_sum_close(sh_project(env, quadrature="band-limited"), RANDOM_SH, terms, axis=0)


def test_band_limited_weights_stay_close_to_solid_angles():
    weights = equirect_band_limited_weights(256, 512)
    omega = equirect_solid_angles(256, 512)
    assert_sum_close(weights.sum(), 4 * np.pi, weights)
    assert np.abs(weights / omega - 1).max() < 2e-4
    # a constant has no band >= 1 content: those coefficients are cancellation sums over 8192 texels,
    # zero to rounding (8 sqrt(n) eps64 sum|terms| ~ 5e-13; a wrong row weight gives 1e-6 or more)
    env = np.ones((64, 128, 3))
    constant = sh_project(env, quadrature="band-limited")
    terms = _projection_terms(env, equirect_band_limited_weights(64, 128), equirect_directions(64, 128))
    assert_sum_close(constant[1:], 0.0, terms[:, 1:], axis=0)
    with pytest.raises(DermisError, match="3 x 3"):
        sh_project(np.ones((6, 2, 2, 3)), quadrature="band-limited")
    with pytest.raises(DermisError, match="5 rows"):
        sh_project(np.ones((4, 8, 3)), quadrature="band-limited")
    with pytest.raises(DermisError, match="quadrature"):
        sh_project(np.ones((8, 16, 3)), quadrature="simpson")


def test_bright_regions_land_on_the_documented_axes():
    h = 32
    top = np.zeros((h, 2 * h, 3))
    top[:4] = 1.0  # rows at the top: +Y
    assert sh_project(top)[1, 0] > 0.1 and abs(sh_project(top)[2, 0]) < 1e-12
    centre = np.zeros((h, 2 * h, 3))
    centre[h // 2 - 2 : h // 2 + 2, h - 2 : h + 2] = 1.0  # image centre: -Z
    sh = sh_project(centre)
    assert sh[2, 0] < 0 and abs(sh[3, 0]) < 1e-12 and abs(sh[1, 0]) < 1e-12
    right = np.zeros((h, 2 * h, 3))
    right[h // 2 - 2 : h // 2 + 2, 3 * h // 2 - 2 : 3 * h // 2 + 2] = 1.0  # u = 0.75: +X
    assert sh_project(right)[3, 0] > 0
    cube = np.zeros((6, 8, 8, 3))
    cube[0] = 1.0  # +X face
    sh = sh_project(cube)
    assert sh[3, 0] > 0 and abs(sh[1, 0]) < 1e-12 and abs(sh[2, 0]) < 1e-12


@pytest.mark.parametrize("size", [3, 8, 33])
def test_band_limited_cube_quadrature_recovers_coefficients_to_rounding(size):
    env = sh_render_cubemap(RANDOM_SH, size)
    weights = cubemap_band_limited_weights(size)
    terms = _projection_terms(env, weights, cubemap_directions(size))
    assert_sum_close(sh_project(env, quadrature="band-limited"), RANDOM_SH, terms, axis=0)
    ones = np.ones((6, size, size, 3))
    constant = sh_project(ones, quadrature="band-limited")
    assert_sum_close(constant[1:], 0.0, _projection_terms(ones, weights, cubemap_directions(size))[:, 1:], axis=0)
