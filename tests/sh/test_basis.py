"""The SH basis: published constants, orthonormality, sign convention, zonal rotation."""

import numpy as np
import pytest

from _tolerance import assert_sum_close
from dermis import DermisError
from dermis.sh import sh_basis, sh_evaluate, zonal_to_sh


def _sphere_rule(n_theta=24, n_phi=24):
    """Product rule exact for polynomials of degree < 2 n_theta in z and trig degree < n_phi in phi."""
    z, wz = np.polynomial.legendre.leggauss(n_theta)
    phi = 2 * np.pi * np.arange(n_phi) / n_phi
    r = np.sqrt(1 - z**2)
    d = np.stack(
        [r[:, None] * np.cos(phi), r[:, None] * np.sin(phi), np.broadcast_to(z[:, None], (n_theta, n_phi))], -1
    )
    w = wz[:, None] * np.full(n_phi, 2 * np.pi / n_phi)
    return d.reshape(-1, 3), w.reshape(-1)


def test_constants_are_the_published_values():
    # Ramamoorthi & Hanrahan 2001, eq. 3, to the 6 digits printed there
    x, y, z = 0.48, -0.6, 0.64
    y_ = sh_basis([x, y, z])
    expected = [
        0.282095,
        0.488603 * y,
        0.488603 * z,
        0.488603 * x,
        1.092548 * x * y,
        1.092548 * y * z,
        0.315392 * (3 * z * z - 1),
        1.092548 * x * z,
        0.546274 * (x * x - y * y),
    ]
    np.testing.assert_allclose(y_, expected, atol=2e-6)


def test_basis_is_orthonormal():
    d, w = _sphere_rule()
    y = sh_basis(d)
    # the rule is exact for these degree-4 products: the Gram matrix is I to the rounding of its 576-term sums
    terms = y[:, :, None] * (y * w[:, None])[:, None, :]
    assert_sum_close(y.T @ (y * w[:, None]), np.eye(9), terms, axis=0)


def test_directions_are_normalised_and_any_shape_works():
    d = np.random.default_rng(0).normal(size=(4, 5, 3))
    np.testing.assert_allclose(sh_basis(d), sh_basis(d * 7.5), atol=1e-15)
    assert sh_basis(d).shape == (4, 5, 9)
    assert sh_evaluate(np.ones((9, 3)), d).shape == (4, 5, 3)
    with pytest.raises(DermisError):
        sh_basis([0.0, 0.0, 0.0])
    with pytest.raises(DermisError):
        sh_basis([1.0, np.nan, 0.0])
    with pytest.raises(DermisError):
        sh_evaluate(np.ones((4, 3)), d)


def test_zonal_rotation_matches_direct_projection():
    axis = np.array([0.3, -0.5, 0.81])
    axis /= np.linalg.norm(axis)
    d, w = _sphere_rule()
    mu = d @ axis
    f = 0.7 + 0.2 * mu + 0.4 * (3 * mu**2 - 1) / 2  # zonal about axis, band-limited
    terms = sh_basis(d) * (f * w)[:, None]
    direct = terms.sum(axis=0)
    # its zonal coefficients about +Z: z_l = 2 pi Int f Y_l0 sin dtheta
    c = np.sqrt((2 * np.arange(3) + 1) / (4 * np.pi))
    zonal = 2 * np.pi * c * np.array([2 * 0.7, 2 * 0.2 / 3, 2 * 0.4 / 5])
    assert_sum_close(zonal_to_sh(zonal, axis)[:, 0], direct, terms, axis=0)
