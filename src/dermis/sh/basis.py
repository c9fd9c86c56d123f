"""Real spherical harmonics up to band 2: the one basis and sign convention dermis uses.

Coefficients are stored in the order (l, m) = (0,0), (1,-1), (1,0), (1,1), (2,-2), (2,-1), (2,0),
(2,1), (2,2), index ``l (l + 1) + m``, and the functions of a unit direction (x, y, z) are

=====  ====================================  =====  ====================================
index  Y_lm                                  index  Y_lm
=====  ====================================  =====  ====================================
0      0.282095                              5      1.092548 y z
1      0.488603 y                            6      0.315392 (3 z^2 - 1)
2      0.488603 z                            7      1.092548 x z
3      0.488603 x                            8      0.546274 (x^2 - y^2)
4      1.092548 x y
=====  ====================================  =====  ====================================

All signs are positive: there is no Condon-Shortley phase (-1)^m, as in Sloan's "Stupid SH tricks"
tables with the phase removed and in most engine code. The basis is orthonormal over the sphere.
The zonal functions Y_l0 are symmetric about +Z; this is a property of the basis, not of the scene:
scene axes (+Y up) come in only where an image is mapped to directions (:mod:`dermis.sh.projection`).

References
----------
.. [1] Sloan, P.-P. (2008). Stupid spherical harmonics (SH) tricks. Game Developers Conference.
   Appendix A2: real SH polynomials up to band 2.
.. [2] Ramamoorthi, R., Hanrahan, P. (2001). An efficient representation for irradiance
   environment maps. SIGGRAPH 2001, eq. 3 (the same polynomials, with y, z, x order for l = 1).
"""

from __future__ import annotations

import numpy as np

from dermis.errors import DermisError
from dermis.validation import RADIANCE, reals

#: Number of real SH coefficients up to and including band 2.
CONSTANT_SH_COUNT = 9

#: Band l of each coefficient index, shape (9,).
DATA_SH_BAND = np.array([0, 1, 1, 1, 2, 2, 2, 2, 2])

#: Order m of each coefficient index, shape (9,).
DATA_SH_ORDER = np.array([0, -1, 0, 1, -2, -1, 0, 1, 2])

#: Normalisation constants, exact: Y00 = 1 / (2 sqrt(pi)) and so on [1]_.
CONSTANT_SH_Y00 = 0.5 * np.sqrt(1.0 / np.pi)
CONSTANT_SH_Y1 = np.sqrt(3.0 / (4.0 * np.pi))
CONSTANT_SH_Y2_XY = 0.5 * np.sqrt(15.0 / np.pi)
CONSTANT_SH_Y20 = 0.25 * np.sqrt(5.0 / np.pi)
CONSTANT_SH_Y22 = 0.25 * np.sqrt(15.0 / np.pi)

#: Zonal normalisation c_l with Y_l0 = c_l P_l(z), l = 0, 1, 2: sqrt((2l + 1) / 4 pi), shape (3,).
DATA_ZH_NORMALISATION = np.sqrt((2.0 * np.arange(3) + 1.0) / (4.0 * np.pi))

#: Rotation factor sqrt(4 pi / (2l + 1)) that turns a zonal coefficient z_l about axis d into the
#: SH coefficients z_l sqrt(4 pi / (2l + 1)) Y_lm(d) (Sloan 2008, "Zonal harmonics"), shape (3,).
DATA_ZH_ROTATION = np.sqrt(4.0 * np.pi / (2.0 * np.arange(3) + 1.0))


def unit_directions(directions, name: str = "directions") -> np.ndarray:
    """Return ``directions`` (..., 3) as float64 unit vectors; zero or non-finite ones are an error."""
    directions = reals(directions, name, min_size=0)
    if directions.ndim == 0 or directions.shape[-1] != 3:
        raise DermisError(f"{name} must have shape (..., 3), got {directions.shape}")
    # Components beyond 1e150 would overflow the squared length; scale by the largest first.
    largest = np.max(np.abs(directions), axis=-1, keepdims=True) if directions.size else directions[..., :1]
    scaled = directions / np.where(largest > 0.0, largest, 1.0)
    length = np.linalg.norm(scaled, axis=-1, keepdims=True)
    if np.any(length == 0.0):
        raise DermisError(f"{name} must be non-zero vectors")
    return scaled / length


def sh_basis(directions) -> np.ndarray:
    """The nine real SH functions at unit ``directions``.

    Parameters
    ----------
    directions : array_like, shape (..., 3)
        Directions (x, y, z); normalised here, so any non-zero length is accepted.

    Returns
    -------
    ndarray, shape (..., 9)
        Y_lm in the order of :data:`DATA_SH_BAND`, float64.

    Examples
    --------
    >>> sh_basis([0.0, 0.0, 1.0]).round(6).tolist()
    [0.282095, 0.0, 0.488603, 0.0, 0.0, 0.0, 0.630783, 0.0, 0.0]
    """
    d = unit_directions(directions)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    return np.stack(
        [
            np.full_like(x, CONSTANT_SH_Y00),
            CONSTANT_SH_Y1 * y,
            CONSTANT_SH_Y1 * z,
            CONSTANT_SH_Y1 * x,
            CONSTANT_SH_Y2_XY * x * y,
            CONSTANT_SH_Y2_XY * y * z,
            CONSTANT_SH_Y20 * (3.0 * z * z - 1.0),
            CONSTANT_SH_Y2_XY * x * z,
            CONSTANT_SH_Y22 * (x * x - y * y),
        ],
        axis=-1,
    )


def as_coefficients(sh, name: str = "sh") -> np.ndarray:
    """Validate SH coefficients: shape (9,) or (9, 3) (RGB last); returns float64 (9, 3)."""
    sh = reals(sh, name, RADIANCE)
    if sh.shape == (CONSTANT_SH_COUNT,):
        sh = np.repeat(sh[:, None], 3, axis=1)
    if sh.shape != (CONSTANT_SH_COUNT, 3):
        raise DermisError(f"{name} must have shape (9, 3) (nine coefficients, RGB), got {sh.shape}")
    return sh


def as_zonal(zonal, name: str = "zonal coefficients") -> np.ndarray:
    """Validate zonal coefficients: shape (3,) or (3, 3) (band, RGB); returns float64 (3, 3)."""
    zonal = reals(zonal, name, RADIANCE)
    if zonal.shape == (3,):
        zonal = np.repeat(zonal[:, None], 3, axis=1)
    if zonal.shape != (3, 3):
        raise DermisError(f"{name} must have shape (3,) or (3, 3), got {zonal.shape}")
    return zonal


def sh_evaluate(sh, directions) -> np.ndarray:
    """Radiance reconstructed from SH coefficients in ``directions``.

    Parameters
    ----------
    sh : array_like, shape (9, 3)
        Radiance coefficients (RGB last), as :func:`dermis.sh.sh_project` returns.
    directions : array_like, shape (..., 3)
        Directions, normalised here.

    Returns
    -------
    ndarray, shape (..., 3)
        sum_lm L_lm Y_lm(d), float64, in the units of ``sh``.
    """
    return sh_basis(directions) @ as_coefficients(sh)


def zonal_to_sh(zonal, axis) -> np.ndarray:
    """SH coefficients of a function symmetric about ``axis`` from its zonal coefficients.

    Parameters
    ----------
    zonal : array_like, shape (3,) or (3, 3)
        z_l = 2 pi Int_0^pi f(theta) Y_l0(theta) sin(theta) dtheta, l = 0, 1, 2, with theta the
        angle from ``axis``; (3, 3) is (band, RGB).
    axis : array_like, shape (3,)
        The symmetry axis, normalised here.

    Returns
    -------
    ndarray, shape (9, 3)
        f_lm = sqrt(4 pi / (2l + 1)) z_l Y_lm(axis) (Sloan 2008, section "Zonal harmonics").
    """
    zonal = as_zonal(zonal)
    basis = sh_basis(axis)
    if basis.shape != (CONSTANT_SH_COUNT,):
        raise DermisError(f"axis must be one direction of shape (3,), got {np.shape(axis)}")
    return (basis * DATA_ZH_ROTATION[DATA_SH_BAND])[:, None] * zonal[DATA_SH_BAND]
