"""Penner's pre-integrated skin lookup texture D(N.L, curvature).

Layout of every baked texture, shape (height, width, channels), float32, linear:

* texel [j, i] holds D at N.L = 2 (i + 0.5) / width - 1 (texel centres; u = N.L * 0.5 + 0.5);
* curvature kappa = kappa_max (j + 0.5) / height in 1/mm, radius r = 1 / kappa; row j = 0 is the
  lowest curvature and the first row stored in image files (top of the image, v = 0 in D3D/GL);
* every geometry is normalised by its kernel's own integral, so D -> saturate(N.L) as kappa -> 0.

Geometries
----------
``"ring"``
    Penner & Borshukov's (2011) ring over the full circle -pi..pi with the line-integrated profile
    K(2 r sin(x/2)): the exact answer for a cylinder of radius r.
``"sphere"``
    The exact integral over a sphere of radius r with the 2-D profile R(chord); energy conserving:
    Int_{-1}^{1} D dmu = 1/2 for every curvature.
``"penner-book"``
    The ring as printed in GPU Pro 2: x over -pi/2..pi/2 only and every Gaussian variance scaled by
    1.414. For any profile this is the kernel K(c / sqrt(1.414)) (for a Gaussian sum exactly the
    printed variances x 1.414; the 1/sqrt(1.414) change of normalisation cancels in D).
``"ue4"``
    One grey channel for UE4's Preintegrated Skin shading model, which shades default-lit Lambert
    saturate(N.L) and adds LUT(saturate(N.L * 0.5 + 0.5), 1 - Opacity) * SubsurfaceColor. The texel
    holds the Rec.709 luminance of the ring LUT minus Lambert,
    ``0.2126 D_r + 0.7152 D_g + 0.0722 D_b - saturate(N.L)``, so that Lambert + LUT equals the
    pre-integrated luminance exactly. It is positive on the shadowed side (the light that wraps
    round the terminator) and negative where curvature darkens the lit side; an unsigned texture
    format clamps the negative part to 0 (then lit skin keeps Lambert's brightness). Row j = 0 is
    kappa -> 0, i.e. v = 1 - Opacity = 0 at Opacity = 1.

Accuracy and speed
------------------
Gaussian sums (``profile.gaussians`` not None) take closed-form paths for ``ring``, ``sphere`` and
``ue4`` (:mod:`dermis.bake._ring`, :mod:`dermis.bake._sphere`): per lobe a Fourier (ring) or
Legendre (sphere) series of Bessel-function ratios while the lobe is wide, and an asymptotic
series in a window around the terminator once it is narrow, about 1e-12 from adaptive quadrature
before the float32 rounding (3e-8). Only the N.L >= 0 half is integrated; the other half follows
from the exact identity D(-mu) = D(mu) - m mu (m the lobe-weighted first moment), because
saturate(c) - saturate(-c) = c. The inner loops run in Numba (compiled on first use, then cached).
Other profiles, and ``penner-book`` (whose kernel is cut at pi/2), are integrated by composite
quadrature on graded panels, about 1e-10 from adaptive quadrature and several times slower; the
profile is evaluated only once per call (its Chebyshev interpolant serves every curvature).
:func:`evaluate_preintegrated_grid` evaluates a curvature x N.L grid with the bakers' per-row
machinery, much faster than the same points through :func:`evaluate_preintegrated`. Baked values
are clamped to [0, 1] and made exactly non-decreasing along u, which removes rounding noise of
order 1e-17 in deep shadow (the integrals themselves have both properties).

References
----------
.. [1] Penner, E., Borshukov, G. (2011). Pre-integrated skin shading. GPU Pro 2, 41-55. The ring
   integral (eq. 1), the lookup by N.L and 1/r, and the printed appendix (-pi/2..pi/2, v x 1.414).
.. [2] Penner, E. (2011). Pre-integrated skin rendering. SIGGRAPH Advances in Real-Time Rendering.
.. [3] ITU-R BT.709-6 (2015). Luminance weights 0.2126, 0.7152, 0.0722.
.. [4] Epic Games (2014-2021). Unreal Engine 4, ShadingModels.ush, PreintegratedSkinBxDF.
"""

from __future__ import annotations

import numpy as np

from dermis._jit import jit
from dermis.bake import _numpy_loops
from dermis.bake._ring import (
    SERIES_LIMIT,
    accumulate_windows,
    lobe_constants,
    ring_basis,
    ring_general,
    ring_lobe_mass,
    ring_series_coefficients,
    window_half_sine,
)
from dermis.bake._sphere import (
    sphere_basis,
    sphere_general,
    sphere_lobe_mass,
    sphere_series_coefficients,
    sphere_window_lobes,
)
from dermis.errors import DermisError
from dermis.profiles import Profile
from dermis.profiles import profile as _lookup_profile
from dermis.validation import (
    CONSTANT_MAXIMUM_TEXTURE_SIZE,
    CURVATURE,
    Range,
    choice,
    largest_curvature,
    reals,
    texel_count,
)

#: Geometries :func:`bake_preintegrated` understands.
GEOMETRIES = ("ring", "sphere", "penner-book", "ue4")

#: Penner & Borshukov's (2011) printed variance scale for the ring (GPU Pro 2 appendix code).
CONSTANT_PENNER_BOOK_VARIANCE_SCALE = 1.414

#: Rec.709 luminance weights (ITU-R BT.709-6), RGB.
CONSTANT_REC709_LUMINANCE = np.array([0.2126, 0.7152, 0.0722])

#: Largest width or height accepted, texels.
MAXIMUM_SIZE = CONSTANT_MAXIMUM_TEXTURE_SIZE

#: Kernel tail (fraction of the total reflectance) that the integrators may ignore.
_SUPPORT_TOLERANCE = 1e-13


def _as_profile(profile_) -> Profile:
    return _lookup_profile(profile_)


def _check_geometry(geometry) -> str:
    return choice(geometry, "geometry", GEOMETRIES)


def _ring_kernel(profile_: Profile, scale: float = 1.0):
    if scale == 1.0:
        return profile_.line_integrated
    return lambda chord: profile_.line_integrated(np.asarray(chord) * scale)


#: Texels baked at once by the Gaussian fast path (bounds its working memory).
_TEXELS_PER_CHUNK = 1 << 18

#: Texels (rows x N.L values) integrated at once by the general paths (bounds their memory).
_QUERIES_PER_CHUNK = 1 << 14

#: Radii beyond this (mm) are baked as this: D equals saturate(N.L) there to far below float32.
_RADIUS_CAP_MM = 1e12


def _gaussian_lobes(geometry: str, variances: np.ndarray, weights: np.ndarray, radius: np.ndarray):
    """Series coefficients and terminator-window lobes of a Gaussian sum at each radius.

    Returns
    -------
    coefficients : ndarray, shape (R, 3, B)
        Per radius and channel, the coefficients on the geometry's basis (series + saturate).
    window_k : ndarray, shape (R, L)
        Ring-lobe concentrations whose terminator windows still have to be added.
    window_weight : ndarray, shape (R, L, 3)
        Their normalised weights (0 for lobes handled entirely by the series).
    """
    k = (np.minimum(radius, _RADIUS_CAP_MM)[:, None] / np.sqrt(variances)) ** 2  # (R, n)
    k = np.maximum(k, 1e-300)
    large = k >= SERIES_LIMIT
    if geometry == "ring":
        mass, coefficients = ring_lobe_mass(k, variances), ring_series_coefficients(k)
    else:
        mass, coefficients = sphere_lobe_mass(k), sphere_series_coefficients(k)
    lobe_weight = mass[..., None] * weights  # (R, n, 3)
    lobe_weight /= lobe_weight.sum(axis=1, keepdims=True)
    mixed = np.matmul(lobe_weight.transpose(0, 2, 1), coefficients)  # (R, 3, B)
    lobe_weight = np.where(large[..., None], lobe_weight, 0.0)
    if geometry == "ring":
        return mixed, np.where(large, k, SERIES_LIMIT), lobe_weight
    ring_k, ring_weight = sphere_window_lobes(np.where(large, k, SERIES_LIMIT))  # (R, n, q)
    window_weight = lobe_weight[:, :, None, :] * ring_weight[..., None]
    lobes = ring_k.shape[1] * ring_k.shape[2]
    return mixed, ring_k.reshape(radius.size, lobes), window_weight.reshape(radius.size, lobes, 3)


def _gaussian_grid(geometry: str, variances, weights, width: int, radius: np.ndarray, out: np.ndarray) -> None:
    """Fill ``out`` (R, width, 3) with D of a Gaussian sum at the texel centres of N.L x radius (R,).

    Only the texels with N.L >= 0 are integrated. The rest follow from the exact identity
    D(-mu) = D(mu) - m mu, with m the lobe-weighted first moment (I1/I0 on the ring, coth k - 1/k
    on the sphere), which holds because saturate(c) - saturate(-c) = c: the series' even orders
    and every terminator-window correction are even in mu, and the remaining odd part is
    (m_series + m_window) mu with the saturate column contributing sat(mu) - sat(-mu) = mu.
    """
    half = width // 2
    mu = 2.0 * (np.arange(half, width) + 0.5) / width - 1.0  # N.L >= 0, increasing
    basis_t = np.ascontiguousarray((ring_basis(mu) if geometry == "ring" else sphere_basis(mu)).T)  # (B, m)
    b_half_sine = np.sin(0.5 * np.arcsin(mu))
    mixed, window_k, window_weight = _gaussian_lobes(geometry, variances, weights, radius)
    odd_slope = 2.0 * mixed[:, :, 1] + mixed[:, :, -1]  # (R, 3): D(mu) - D(-mu) = odd_slope * mu
    row, lobe = np.nonzero(np.any(window_weight > 0.0, axis=-1))
    lobe_k = window_k[row, lobe]
    lobe_hi = np.searchsorted(b_half_sine, window_half_sine(lobe_k), side="left")
    lobe_constants_ = lobe_constants(lobe_k)
    lobe_weight_ = window_weight[row, lobe]
    rows_per_chunk = max(1, _TEXELS_PER_CHUNK // width)
    for start in range(0, radius.size, rows_per_chunk):
        stop = min(start + rows_per_chunk, radius.size)
        count = stop - start
        table = (mixed[start:stop].reshape(count * 3, -1) @ basis_t).reshape(count, 3, mu.size)
        members = slice(*np.searchsorted(row, [start, stop]))
        accumulate_windows(
            table,
            mu,
            b_half_sine,
            row[members] - start,
            np.zeros_like(row[members]),
            lobe_hi[members],
            lobe_constants_[members],
            lobe_weight_[members],
        )
        _finish_rows(table, odd_slope[start:stop], mu, out[start:stop])


@jit(numpy_version=_numpy_loops.finish_rows, work=_numpy_loops.finish_rows_work, nogil=True)
def _finish_rows(positive, odd_slope, mu, out):
    """Write rows of D from their N.L >= 0 half: mirror, clamp to [0, 1], make non-decreasing.

    ``positive`` (r, 3, m) holds D at mu (m,) >= 0; ``out`` (r, w, 3) receives the full rows, with
    D(-mu) = D(mu) - odd_slope * mu on the mirrored side (see :func:`_gaussian_grid`). D lies in
    [0, 1] and never decreases with N.L; the clamp and running maximum remove the ~1e-17 rounding
    of the series in deep shadow.
    """
    rows, width = out.shape[0], out.shape[1]
    half = width // 2
    running = np.zeros(3)
    for r in range(rows):
        running[:] = 0.0
        for i in range(width):
            for c in range(3):
                if i < half:
                    j = width - 1 - i - half
                    value = positive[r, c, j] - odd_slope[r, c] * mu[j]
                else:
                    value = positive[r, c, i - half]
                running[c] = max(running[c], min(max(value, 0.0), 1.0))
                out[r, i, c] = running[c]


def _gaussian_points(geometry: str, variances, weights, mu: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """D of a Gaussian sum at points (mu (m,), radius (m,)), shape (m, 3)."""
    basis = ring_basis(mu) if geometry == "ring" else sphere_basis(mu)  # (m, B)
    unique, inverse = np.unique(radius, return_inverse=True)  # points often share curvatures
    mixed, window_k, window_weight = (table[inverse] for table in _gaussian_lobes(geometry, variances, weights, unique))
    result = np.einsum("mb,mcb->cm", basis, mixed)[None]  # (1, 3, m)
    b_half_sine = np.sin(0.5 * np.arcsin(mu))
    inside = np.any(window_weight > 0.0, axis=-1) & (np.abs(b_half_sine)[:, None] < window_half_sine(window_k))
    point, lobe = np.nonzero(inside)
    accumulate_windows(
        result,
        mu,
        b_half_sine,
        np.zeros_like(point),
        point,
        point + 1,
        lobe_constants(window_k[point, lobe]),
        window_weight[point, lobe],
    )
    return result[0].T


def _gaussian_rows(geometry: str, variances, weights, mu: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """D of a Gaussian sum at every mu (m,) for every radius (R,), unclamped, shape (R, m, 3).

    The grid form of :func:`_gaussian_points`: the basis is built once for all rows and the lobe
    constants once per row. The mu are visited in order of |sin(b/2)|, so that every lobe's
    terminator window is a prefix of them (the window test is |sin(b/2)| < its half-width).
    """
    b_half_sine = np.sin(0.5 * np.arcsin(mu))
    order = np.argsort(np.abs(b_half_sine), kind="stable")
    mu_sorted, sine_sorted = mu[order], b_half_sine[order]
    basis_t = np.ascontiguousarray((ring_basis(mu_sorted) if geometry == "ring" else sphere_basis(mu_sorted)).T)
    out = np.empty((radius.size, mu.size, 3))
    rows_per_chunk = max(1, _TEXELS_PER_CHUNK // max(mu.size, 1))
    for start in range(0, radius.size, rows_per_chunk):
        radii = radius[start : start + rows_per_chunk]
        mixed, window_k, window_weight = _gaussian_lobes(geometry, variances, weights, radii)
        table = (mixed.reshape(radii.size * 3, -1) @ basis_t).reshape(radii.size, 3, mu.size)
        row, lobe = np.nonzero(np.any(window_weight > 0.0, axis=-1))
        lobe_k = window_k[row, lobe]
        lobe_hi = np.searchsorted(np.abs(sine_sorted), window_half_sine(lobe_k), side="left")
        accumulate_windows(
            table,
            mu_sorted,
            sine_sorted,
            row,
            np.zeros_like(row),
            lobe_hi,
            lobe_constants(lobe_k),
            window_weight[row, lobe],
        )
        out[start : start + radii.size, order] = table.transpose(0, 2, 1)
    return out


def _general_rows(profile_: Profile, geometry: str, mu: np.ndarray, curvature: np.ndarray):
    """D by quadrature for every curvature (h,) at every mu (m,).

    Returns
    -------
    values : ndarray, shape (h, m, 3), float64
        Unclamped D; a zero curvature gives Lambert's saturate(mu) exactly (the kappa -> 0 limit).
    first_moment : ndarray, shape (h, 3)
        Per row, m such that D(-mu) = D(mu) - m mu.
    """
    theta = np.arccos(np.clip(mu, -1.0, 1.0))
    support = float(np.max(profile_.support_radius(_SUPPORT_TOLERANCE)))
    if geometry == "penner-book":
        scale = 1.0 / np.sqrt(CONSTANT_PENNER_BOOK_VARIANCE_SCALE)
        kernel, support, half_range = _ring_kernel(profile_, scale), support / scale, 0.5 * np.pi
    else:
        kernel, half_range = _ring_kernel(profile_), np.pi
    values = np.empty((curvature.size, mu.size, 3))
    first_moment = np.ones((curvature.size, 3))
    flat = curvature == 0.0
    values[flat] = np.maximum(mu, 0.0)[:, None]
    curved = np.flatnonzero(~flat)
    radius = np.minimum(1.0 / curvature[curved], _RADIUS_CAP_MM)
    rows_per_chunk = max(1, _QUERIES_PER_CHUNK // max(mu.size, 1))
    for start in range(0, curved.size, rows_per_chunk):
        rows, radii = curved[start : start + rows_per_chunk], radius[start : start + rows_per_chunk]
        if geometry == "sphere":
            values[rows], first_moment[rows] = sphere_general(profile_.reflectance, support, radii, theta)
        else:
            values[rows], first_moment[rows] = ring_general(kernel, support, radii, theta, half_range)
    return values, first_moment


def _general_grid(profile_: Profile, geometry: str, width: int, curvature: np.ndarray, out: np.ndarray) -> None:
    """Fill ``out`` (h, width, 3) by quadrature at the texel centres, integrating only N.L >= 0.

    The other half follows from D(-mu) = D(mu) - m mu, exact for every kernel (see
    :func:`_gaussian_grid`).
    """
    mu = 2.0 * (np.arange(width // 2, width) + 0.5) / width - 1.0
    rows_per_chunk = max(1, _TEXELS_PER_CHUNK // width)
    for start in range(0, curvature.size, rows_per_chunk):
        stop = min(start + rows_per_chunk, curvature.size)
        values, first_moment = _general_rows(profile_, geometry, mu, curvature[start:stop])
        _finish_rows(np.ascontiguousarray(values.transpose(0, 2, 1)), first_moment, mu, out[start:stop])


def _fast_path(profile_: Profile, geometry: str) -> tuple[np.ndarray, np.ndarray] | None:
    """The profile's Gaussians (variances, weights) when ``geometry`` has their closed form, else None."""
    return profile_.gaussians if geometry in ("ring", "sphere") else None


def _to_ue4(rgb: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """Rec.709 luminance of D minus Lambert, with a trailing channel axis of 1."""
    return (rgb @ CONSTANT_REC709_LUMINANCE - np.maximum(mu, 0.0))[..., None]


#: N.L, a cosine.
COSINE = Range(-1.0, 1.0)


def _check_points(n_dot_l, curvature) -> tuple[np.ndarray, np.ndarray]:
    return reals(n_dot_l, "n_dot_l", COSINE, min_size=0), reals(curvature, "curvature", CURVATURE, min_size=0)


def evaluate_preintegrated_grid(profile, n_dot_l, curvature, geometry: str = "ring") -> np.ndarray:
    """D on the grid curvature x N.L, without a texture's discretisation.

    Equal to ``evaluate_preintegrated(profile, n_dot_l[None, :], curvature[:, None], geometry)``
    to rounding (about 1e-15), and much faster for many points: the per-row machinery of the
    bakers (series basis, lobe constants, kernel integrals) is set up once per curvature and once
    per N.L instead of once per point.

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile or a name for :func:`dermis.profile`.
    n_dot_l : array_like, shape (q,)
        Cosines between the normal and the light, in [-1, 1], in any order.
    curvature : array_like, shape (n,)
        Curvatures kappa = 1 / r in 1/mm, in [0, 100] (0 gives Lambert).
    geometry : {"ring", "sphere", "penner-book", "ue4"}
        As in :func:`bake_preintegrated`.

    Returns
    -------
    ndarray, shape (n, q, 3) (shape (n, q, 1) for ``"ue4"``), float64
        D clamped to [0, 1] (``"ue4"``: luminance minus Lambert).
    """
    geometry = _check_geometry(geometry)
    profile_ = _as_profile(profile)
    mu, kappa = _check_points(n_dot_l, curvature)
    if mu.ndim != 1 or kappa.ndim != 1:
        raise DermisError(f"n_dot_l and curvature must be 1-D, got shapes {mu.shape} and {kappa.shape}")
    base = "ring" if geometry == "ue4" else geometry
    gaussians = _fast_path(profile_, base)
    if gaussians is not None:
        variances, weights = gaussians
        result = np.empty((kappa.size, mu.size, 3))
        curved = kappa > 0.0
        result[curved] = _gaussian_rows(base, variances, weights, mu, 1.0 / kappa[curved])
        result[~curved] = np.maximum(mu, 0.0)[:, None]
    else:
        result = _general_rows(profile_, base, mu, kappa)[0]
    np.clip(result, 0.0, 1.0, out=result)
    if geometry == "ue4":
        result = _to_ue4(result, mu)
    return result


def evaluate_preintegrated(profile, n_dot_l, curvature, geometry: str = "ring") -> np.ndarray:
    """D at arbitrary (N.L, curvature) points, without a texture's discretisation.

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile or a name for :func:`dermis.profile`.
    n_dot_l : array_like, shape (...)
        Cosine between the normal and the light direction, in [-1, 1].
    curvature : array_like, shape (...)
        Curvature kappa = 1 / r in 1/mm, in [0, 100] (0 gives Lambert); broadcast against
        ``n_dot_l``.
    geometry : {"ring", "sphere", "penner-book", "ue4"}
        As in :func:`bake_preintegrated`.

    Returns
    -------
    ndarray, shape (..., 3) (shape (..., 1) for ``"ue4"``), float64
        D clamped to [0, 1] (``"ue4"``: luminance minus Lambert), as in the module notes.
    """
    geometry = _check_geometry(geometry)
    profile_ = _as_profile(profile)
    try:
        mu, kappa = np.broadcast_arrays(*_check_points(n_dot_l, curvature))
    except ValueError as error:
        raise DermisError(f"n_dot_l and curvature must broadcast together: {error}") from None
    flat_mu, flat_kappa = mu.reshape(-1), kappa.reshape(-1)
    base = "ring" if geometry == "ue4" else geometry
    result = np.empty((flat_mu.size, 3))
    gaussians = _fast_path(profile_, base)
    if gaussians is not None:
        variances, weights = gaussians
        curved = np.flatnonzero(flat_kappa > 0.0)
        for start in range(0, curved.size, _QUERIES_PER_CHUNK):
            members = curved[start : start + _QUERIES_PER_CHUNK]
            result[members] = _gaussian_points(base, variances, weights, flat_mu[members], 1.0 / flat_kappa[members])
        flat = flat_kappa == 0.0
        result[flat] = np.maximum(flat_mu[flat], 0.0)[:, None]
    else:
        unique, inverse = np.unique(flat_kappa, return_inverse=True)
        for index, value in enumerate(unique):
            members = np.flatnonzero(inverse == index)
            result[members] = _general_rows(profile_, base, flat_mu[members], np.array([value]))[0][0]
    np.clip(result, 0.0, 1.0, out=result)
    if geometry == "ue4":
        result = _to_ue4(result, flat_mu)
    return result.reshape(mu.shape + (result.shape[-1],))


def bake_preintegrated(profile, width: int, height: int, geometry: str = "ring", kappa_max: float = 0.5) -> np.ndarray:
    """Bake Penner's pre-integrated skin LUT.

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile or a name for :func:`dermis.profile` (``"dEon2007"``, ...).
    width, height : int
        Texture size in texels, 1..8192: width along N.L, height along curvature.
    geometry : {"ring", "sphere", "penner-book", "ue4"}
        Which integral to bake (see the module notes).
    kappa_max : float
        Curvature at the top edge of the last row, 1/mm, in (0, 100]
        (:data:`dermis.validation.KAPPA_MAX`): row j holds kappa = kappa_max (j + 0.5) / height.
        The default 0.5/mm means r >= 2 mm.

    Returns
    -------
    ndarray, shape (height, width, 3), float32
        Linear D per RGB channel; shape (height, width, 1) for ``"ue4"``.

    Examples
    --------
    >>> lut = bake_preintegrated("dEon2007", 64, 32)
    >>> lut.shape, lut.dtype
    ((32, 64, 3), dtype('float32'))
    """
    geometry = _check_geometry(geometry)
    width = texel_count(width, "width")
    height = texel_count(height, "height")
    kappa_max = largest_curvature(kappa_max)
    profile_ = _as_profile(profile)
    mu = 2.0 * (np.arange(width) + 0.5) / width - 1.0
    curvature = kappa_max * (np.arange(height) + 0.5) / height
    base = "ring" if geometry == "ue4" else geometry
    # Integrals run in float64 and land in float32 texels, except for ue4's luminance difference.
    table = np.empty((height, width, 3), dtype=np.float64 if geometry == "ue4" else np.float32)
    gaussians = _fast_path(profile_, base)
    if gaussians is not None:
        variances, weights = gaussians
        _gaussian_grid(base, variances, weights, width, 1.0 / curvature, table)
    else:
        _general_grid(profile_, base, width, curvature, table)
    if geometry == "ue4":
        table = _to_ue4(table, mu)
    return table.astype(np.float32, copy=False)
