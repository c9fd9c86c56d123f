"""Irradiance from radiance SH: Lambert's clamped cosine and any other zonal transfer.

A zonal transfer f(theta) about the normal, with zonal coefficients z_l
(z_l = 2 pi Int_0^pi f(theta) Y_l0(theta) sin(theta) dtheta), turns radiance SH L_lm into

    E(n) = sum_l sqrt(4 pi / (2l + 1)) z_l sum_m L_lm Y_lm(n).

For Lambert's clamped cosine f = max(cos(theta), 0), z = (0.886227, 1.023327, 0.495416) and
sqrt(4 pi / (2l + 1)) z_l = A_l = (pi, 2 pi / 3, pi / 4) (Ramamoorthi & Hanrahan 2001). The skin
transfer of :func:`dermis.bake.zh.bake_zh` plugs into the same formula.

References
----------
.. [1] Ramamoorthi, R., Hanrahan, P. (2001). An efficient representation for irradiance environment
   maps. SIGGRAPH 2001: band factors A_l = (pi, 2 pi / 3, pi / 4) and E(n) = sum A_l L_lm Y_lm(n).
.. [2] Sloan, P.-P. (2008). Stupid spherical harmonics (SH) tricks. GDC, section "Zonal harmonics"
   (convolution with a zonal kernel scales band l by sqrt(4 pi / (2l + 1)) z_l).
"""

from __future__ import annotations

import numpy as np

from dermis.errors import DermisError
from dermis.sh.basis import DATA_SH_BAND, DATA_ZH_ROTATION, as_coefficients, as_zonal, sh_basis
from dermis.sh.windowing import sh_window
from dermis.validation import RADIANCE, reals

#: Lambert's band factors A_l = (pi, 2 pi / 3, pi / 4), irradiance over radiance [1]_, shape (3,).
DATA_LAMBERT_BAND_FACTORS = np.array([np.pi, 2.0 * np.pi / 3.0, np.pi / 4.0])

#: Zonal coefficients of the clamped cosine max(cos(theta), 0): (pi Y00, 2 pi Y10' / 3,
#: pi Y20' / 4) = (0.886227, 1.023327, 0.495416), with Y_l0 = Y_l0' P_l [1]_, shape (3,).
DATA_LAMBERT_ZH = DATA_LAMBERT_BAND_FACTORS / DATA_ZH_ROTATION


def sh_convolve_zonal(sh, zonal) -> np.ndarray:
    """Convolve radiance SH with a zonal transfer: E_lm = sqrt(4 pi / (2l + 1)) z_l L_lm.

    Parameters
    ----------
    sh : array_like, shape (9, 3)
        Radiance coefficients.
    zonal : array_like, shape (3,) or (3, 3)
        Zonal coefficients z_l of the transfer, per band (and RGB channel).

    Returns
    -------
    ndarray, shape (9, 3)
        Coefficients of the convolved function; evaluating them with
        :func:`dermis.sh.sh_evaluate` at a normal gives E(n).
    """
    sh = as_coefficients(sh)
    zonal = as_zonal(zonal)
    return sh * (DATA_ZH_ROTATION[:, None] * zonal)[DATA_SH_BAND]


def sh_irradiance(sh, normals, window=None) -> np.ndarray:
    """Lambert irradiance at unit ``normals`` from radiance SH (Ramamoorthi & Hanrahan 2001).

    Parameters
    ----------
    sh : array_like, shape (9, 3)
        Radiance coefficients (W sr^-1 m^-2 or any radiance unit), RGB last.
    normals : array_like, shape (..., 3)
        Surface normals; normalised here (zero vectors are an error).
    window : None, str or array_like of shape (3,), optional
        Band window against ringing: ``"hann"``, ``"lanczos"`` or factors; see
        :mod:`dermis.sh.windowing` for what each does to a directional light.

    Returns
    -------
    ndarray, shape (..., 3)
        E(n) = sum_lm A_l w_l L_lm Y_lm(n), in irradiance units (radiance x sr), float64.

    Examples
    --------
    A constant environment of radiance 1 gives irradiance pi:

    >>> import numpy as np
    >>> sh = np.zeros((9, 3)); sh[0] = 2.0 * np.sqrt(np.pi)
    >>> sh_irradiance(sh, [0.0, 1.0, 0.0]).round(6).tolist()
    [3.141593, 3.141593, 3.141593]
    """
    factors = DATA_LAMBERT_BAND_FACTORS * sh_window(window)
    return sh_basis(normals) @ (as_coefficients(sh) * factors[DATA_SH_BAND, None])


def sh_irradiance_zonal(sh, normals, zonal) -> np.ndarray:
    """Irradiance through zonal transfers at ``normals``: E(n) = sum_l sqrt(4 pi / (2l + 1)) z_l sum_m L_lm Y_lm(n).

    Parameters
    ----------
    sh : array_like, shape (9, 3)
        Radiance coefficients.
    normals : array_like, shape (..., 3)
        Normals, normalised here.
    zonal : array_like, shape (3,), (3, 3) or (..., 3, 3)
        Zonal coefficients [band, RGB]: one transfer for every normal, or one per normal (broadcast
        against ``normals``), e.g. :func:`dermis.bake.zh.zh_lookup` of the skin ZH LUT at each
        point's curvature. :data:`DATA_LAMBERT_ZH` gives :func:`sh_irradiance`.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    zonal = reals(zonal, "zonal coefficients", RADIANCE)
    if zonal.shape == (3,):
        zonal = np.repeat(zonal[:, None], 3, axis=1)
    if zonal.ndim < 2 or zonal.shape[-2:] != (3, 3):
        raise DermisError(
            f"zonal coefficients must be finite with shape (3,), (3, 3) or (..., 3, 3), got {zonal.shape}"
        )
    sh = as_coefficients(sh)
    basis = sh_basis(normals)  # (..., 9)
    factors = DATA_ZH_ROTATION[:, None] * zonal  # (..., 3, 3)
    per_band = np.stack(
        [np.einsum("...k,kc->...c", basis[..., DATA_SH_BAND == band], sh[DATA_SH_BAND == band]) for band in range(3)],
        axis=-2,
    )  # (..., 3 bands, 3)
    return np.sum(per_band * factors, axis=-2)
