"""Zonal-harmonic (ZH) skin transfer per curvature: skin under spherical-harmonics light probes.

Lambert irradiance from a probe is the radiance SH convolved with the clamped cosine. Skin scatters
light under the surface, so its diffuse transfer f(theta) about the normal is the pre-integrated
D(theta) of a curved surface instead; projected to zonal harmonics it replaces Lambert's band
factors (Neubelt & Pettineo 2013, course notes, skin section):

    z_l = 2 pi Int_0^pi f(theta) Y_l0(theta) sin(theta) dtheta,
    E(n) = sum_l sqrt(4 pi / (2l + 1)) z_l sum_m L_lm Y_lm(n),

normalised like the clamped cosine, whose z = (0.886227, 1.023327, 0.495416) (so flat skin is
exactly Lambert). Curvature kappa = 1 / r in 1/mm; a LUT of ``width`` texels holds
kappa = kappa_max (i + 0.5) / width (texel centres, u = kappa / kappa_max).

Methods
-------
``"sphere"`` (default)
    Exact. On a sphere of radius r the diffusion kernel R(chord) is zonal about the shaded point, so
    the ZH of the sphere-geometry D is Lambert's times the kernel's band factors
    s_l = Int K P_l(cos g) dw / Int K dw (Funk-Hecke). For a sum of Gaussians each term is a von
    Mises-Fisher lobe exp(kappa_i cos g) with kappa_i = r^2 / v_i, so in closed form
    s_l = sum_i w_i m_i k_l(kappa_i) / sum_i w_i m_i, m_i = 1 - exp(-2 kappa_i),
    k_1 = coth(kappa) - 1 / kappa, k_2 = 1 - 3 k_1 / kappa (both lose digits as kappa -> 0, so
    kappa < 1 uses the ratio of modified spherical Bessel series i_l / i_0 instead). Any other
    profile is integrated in chord length s: s_l = Int rho(s) P_l(1 - s^2 / 2r^2) ds / Int rho ds
    over s in [0, 2r], rho = 2 pi s R(s), by Gauss-Legendre on geometrically graded panels.
``"ring"``
    The ZH projection of Penner's ring-geometry D over the whole sphere of light directions,
    theta in [0, pi] (the transfer is not zero past 90 degrees), by Gauss-Legendre in theta on
    panels graded towards the terminator, with D from
    :func:`dermis.bake.preintegrated.evaluate_preintegrated_grid` (the LUT baker's own integrator).
``"seed-mc"``
    The 2017 blog's Monte Carlo baseline, kept to measure it: N uniform random theta in
    [0, pi/2] per texel, z_l = (pi/2 / N) sum 2 pi D(theta) Y_l0(theta) sin(theta), D the ring
    geometry. It misses the light that wraps past 90 degrees (a bias) and has 1/sqrt(N) noise. One
    set of samples serves the three bands and channels of a texel; D at the samples is read by
    linear interpolation from 2049 exact values on [0, pi/2] (pointwise error below 7e-6, largest at
    the terminator of nearly flat skin; the noise at 30000 samples is about 4e-3 RMS). As
    kappa -> 0 it tends to Lambert plus noise, Lambert having no part past 90 degrees.

Texture layout (:func:`write_zh_lut`): width x 3 texels, RGB; row l is band l and holds the band
factor z_l / z_l(Lambert) (1 for flat skin; in [0, 1] for ``"sphere"``, so 16-bit PNG holds it
too, while the ring's z_0 exceeds Lambert's, by 10 % for d'Eon's red at 0.5/mm, and needs a float
format); the shaders multiply by Lambert's z_l (``shaders/common_sh.glsl``).

References
----------
.. [1] Neubelt, D., Pettineo, M. (2013). Crafting a next-gen material pipeline for The Order: 1886.
   SIGGRAPH 2013 course: Physically Based Shading in Theory and Practice, course notes, section on
   skin: diffuse transfer projected to ZH per curvature.
.. [2] Penner, E., Borshukov, G. (2011). Pre-integrated skin shading. GPU Pro 2, 41-55 (eq. 1).
.. [3] Ramamoorthi, R., Hanrahan, P. (2001). An efficient representation for irradiance environment
   maps. SIGGRAPH 2001 (A_l; the clamped cosine's ZH).
.. [4] Fisher, R. A. (1953). Dispersion on a sphere. Proc. R. Soc. A 217, 295-305 (the von
   Mises-Fisher distribution; its mean resultant length coth(kappa) - 1 / kappa).
.. [5] "My little journey to next gen skin shading" (blog post, 19 June 2017): 30000-sample Monte
   Carlo ZH over theta in [0, pi/2] of the ring-integrated D, for an emissive sphere and one probe.
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from dermis._jit import jit
from dermis.profiles import Profile
from dermis.profiles import profile as _lookup_profile
from dermis.sh.basis import DATA_ZH_NORMALISATION
from dermis.sh.irradiance import DATA_LAMBERT_ZH
from dermis.validation import (
    CONSTANT_MAXIMUM_TEXTURE_SIZE,
    CURVATURE,
    Range,
    choice,
    count,
    largest_curvature,
    real,
    reals,
    texel_count,
)
from dermis.validation import seed as check_seed

#: Methods :func:`bake_zh` understands.
METHODS = ("sphere", "ring", "seed-mc")

#: Default number of Monte Carlo samples of ``"seed-mc"`` per texel (the 2017 blog's count [5]_).
CONSTANT_SEED_MC_SAMPLES = 30000

#: Largest LUT width accepted, texels.
MAXIMUM_WIDTH = CONSTANT_MAXIMUM_TEXTURE_SIZE

#: Most Monte Carlo samples per texel accepted (about 300 MB of working arrays).
MAXIMUM_SAMPLES = 10**7

#: Below this vMF concentration k_l uses the Bessel-ratio series instead of coth - 1/kappa.
_SERIES_BELOW = 1.0

#: Terms of the i_l series; at kappa < 1 the 16th term is below 1e-30 of the first.
_SERIES_TERMS = 16

#: Kernel tail (fraction of the total reflectance) that the quadrature may ignore.
_SUPPORT_TOLERANCE = 1e-13

#: Gauss-Legendre nodes per panel and panels per graded interval of the chord quadrature.
_NODES_PER_PANEL = 16
_GRADED_PANELS = 40

#: The theta rule of ``"ring"``: panels per side of the terminator, nodes per panel, and the
#: smallest panel as a fraction of pi/2 (the terminator bend is >= 8e-6 rad wide for d'Eon's
#: narrowest lobe at 1e-4/mm; this rule agrees with one of 4x the nodes to 1e-13).
_TERMINATOR_PANELS = 16
_TERMINATOR_NODES = 10
_TERMINATOR_SMALLEST = 1e-6

#: theta samples (on [0, pi/2]) of the exact ring D that ``"seed-mc"`` interpolates.
_SEED_MC_TABLE = 2049

#: Random draws of ``"seed-mc"`` held in memory at once (rows x samples).
_SEED_MC_DRAWS_PER_CHUNK = 1 << 20


def _as_profile(profile_) -> Profile:
    return profile_ if isinstance(profile_, Profile) else _lookup_profile(profile_)


def _check_method(method) -> str:
    return choice(method, "ZH method", METHODS)


def _check_curvature(curvature) -> np.ndarray:
    return reals(curvature, "curvature", CURVATURE).reshape(-1)


def _check_samples(samples) -> int:
    return count(samples, "samples", 1, MAXIMUM_SAMPLES, "per texel")


def _gauss_legendre_panels(edges: np.ndarray, order: int = _NODES_PER_PANEL) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of composite Gauss-Legendre on the panels between ``edges`` (..., p + 1).

    Returns arrays of shape (..., p * order).
    """
    x, w = np.polynomial.legendre.leggauss(order)
    lo, hi = edges[..., :-1, None], edges[..., 1:, None]
    half = 0.5 * (hi - lo)
    nodes = lo + half * (x + 1.0)
    weights = half * w
    shape = edges.shape[:-1] + (-1,)
    return nodes.reshape(shape), weights.reshape(shape)


def _graded_edges(extent: np.ndarray, smallest: float = 1e-9, panels: int = _GRADED_PANELS) -> np.ndarray:
    """Panel edges on [0, extent] graded geometrically towards 0, shape extent.shape + (panels + 1,)."""
    grading = np.concatenate([[0.0], np.geomspace(smallest, 1.0, panels)])
    return np.asarray(extent)[..., None] * grading


# ----------------------------------------------------------------------------------- sphere
def vmf_band_ratios(kappa) -> np.ndarray:
    """k_l(kappa) = Int e^{kappa mu} P_l(mu) dmu / Int e^{kappa mu} dmu for l = 0, 1, 2.

    Parameters
    ----------
    kappa : array_like, shape (...)
        Von Mises-Fisher concentration, >= 0 (inf allowed: the delta lobe, k_l = 1).

    Returns
    -------
    ndarray, shape (..., 3)
        (1, coth(kappa) - 1/kappa, 1 - 3 k_1 / kappa); for kappa < 1 the ratio
        i_l(kappa) / i_0(kappa) of the modified spherical Bessel series
        i_l(x) = x^l sum_n (x^2 / 2)^n / (n! (2l + 2n + 1)!!), which has no cancellation.
    """
    kappa = np.asarray(kappa, dtype=np.float64)
    small = kappa < _SERIES_BELOW
    x = np.where(small, kappa, 0.0)
    half_square = 0.5 * x * x
    series = np.zeros(kappa.shape + (3,))
    for band in range(3):
        term = np.ones_like(x) / _double_factorial(2 * band + 1)
        total = term.copy()
        for n in range(1, _SERIES_TERMS):
            term = term * half_square / (n * (2 * band + 2 * n + 1))
            total = total + term
        series[..., band] = total * x**band
    small_ratios = series / series[..., :1]
    large = np.where(small, 2.0 * _SERIES_BELOW, kappa)
    with np.errstate(invalid="ignore"):
        k1 = np.where(np.isinf(large), 1.0, 1.0 / np.tanh(large) - 1.0 / large)
        k2 = np.where(np.isinf(large), 1.0, 1.0 - 3.0 * k1 / large)
    large_ratios = np.stack([np.ones_like(k1), k1, k2], axis=-1)
    return np.where(small[..., None], small_ratios, large_ratios)


def _double_factorial(n: int) -> float:
    return float(np.prod(np.arange(n, 0, -2))) if n > 0 else 1.0


def _band_factors_gaussians(variances: np.ndarray, weights: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Closed-form s_l for a Gaussian sum at sphere radii (n,): shape (n, 3 bands, 3 channels)."""
    kappa = radius[:, None] ** 2 / variances[None, :]  # (n, g)
    mass = -np.expm1(-2.0 * kappa)  # share of each lobe's 2-D mass that lands on the sphere
    ratios = vmf_band_ratios(kappa)  # (n, g, 3)
    lobe = mass[:, :, None] * weights[None, :, :]  # (n, g, c)
    return np.einsum("ngl,ngc->nlc", ratios, lobe) / lobe.sum(axis=1)[:, None, :]


def _band_factors_quadrature(profile_: Profile, radius: np.ndarray) -> np.ndarray:
    """s_l of any profile at sphere radii (n,) by quadrature in chord length: (n, 3, 3)."""
    support = float(np.max(profile_.support_radius(_SUPPORT_TOLERANCE)))
    extent = np.minimum(2.0 * radius, support)
    nodes, weights = _gauss_legendre_panels(_graded_edges(extent))  # (n, q)
    density = profile_.radial_density(nodes) * weights[..., None]  # (n, q, 3)
    mu = 1.0 - 0.5 * (nodes / radius[:, None]) ** 2
    legendre = np.stack([np.ones_like(mu), mu, 0.5 * (3.0 * mu * mu - 1.0)], axis=1)  # (n, 3, q)
    return np.einsum("nlq,nqc->nlc", legendre, density) / density.sum(axis=1)[:, None, :]


def sphere_band_factors(profile, curvature) -> np.ndarray:
    """Band factors s_l of a profile's kernel on spheres of radius 1 / curvature.

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile or a registry name (``"dEon2007"``).
    curvature : array_like, shape (n,)
        kappa = 1 / r in 1/mm, in [0, 100] (0 gives s_l = 1: flat skin).

    Returns
    -------
    ndarray, shape (3, n, 3)
        s_l [band, curvature, channel], float64; s_0 = 1.

    Examples
    --------
    d'Eon's skin on a sphere of radius 2 mm, red channel:

    >>> s = sphere_band_factors("dEon2007", [0.5])
    >>> s[1:, 0, 0].round(4).tolist()
    [0.7647, 0.5914]
    """
    profile_ = _as_profile(profile)
    curvature = _check_curvature(curvature)
    result = np.ones((curvature.size, 3, 3))
    curved = curvature > 0.0
    if np.any(curved):
        radius = 1.0 / curvature[curved]
        gaussians = profile_.gaussians
        if gaussians is not None:
            result[curved] = _band_factors_gaussians(*gaussians, radius)
        else:
            result[curved] = _band_factors_quadrature(profile_, radius)
    return np.moveaxis(result, 1, 0)


def zh_sphere(profile, curvature) -> np.ndarray:
    """ZH of the sphere-geometry skin transfer, z_l = s_l z_l(Lambert), shape (3, n, 3)."""
    return sphere_band_factors(profile, curvature) * DATA_LAMBERT_ZH[:, None, None]


# ----------------------------------------------------------------------------------- ring
def _ring_transfer(profile_: Profile, cos_theta: np.ndarray, curvature: np.ndarray) -> np.ndarray:
    """Penner's ring D at cos(theta) (q,) for curvatures (n,): shape (n, q, 3).

    Each distinct curvature is integrated once (repeated texels share the result), on the LUT
    baker's grid evaluation.
    """
    from dermis.bake.preintegrated import evaluate_preintegrated_grid

    unique, inverse = np.unique(curvature, return_inverse=True)
    values = evaluate_preintegrated_grid(profile_, cos_theta, unique, geometry="ring")
    return values[inverse.reshape(-1)]


def _terminator_rule(theta_max: float) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, theta_max], graded towards theta = pi/2.

    The ring D of flat-ish skin bends sharply at the terminator (over about sqrt(v) / r radians),
    so the panels shrink geometrically towards pi/2 from both sides.
    """
    graded = partial(_graded_edges, smallest=_TERMINATOR_SMALLEST, panels=_TERMINATOR_PANELS)
    edges = 0.5 * np.pi - graded(np.array(0.5 * np.pi))[::-1]
    if theta_max > 0.5 * np.pi:
        above = 0.5 * np.pi + graded(np.array(theta_max - 0.5 * np.pi))
        edges = np.concatenate([edges, above[1:]])
    return _gauss_legendre_panels(edges, _TERMINATOR_NODES)


def _project_zonal(values: np.ndarray, theta: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """z_l = 2 pi c_l sum_q w_q f(theta_q) P_l(cos theta_q) sin(theta_q); values (n, q, 3) -> (3, n, 3)."""
    mu = np.cos(theta)
    legendre = np.stack([np.ones_like(mu), mu, 0.5 * (3.0 * mu * mu - 1.0)])  # (3, q)
    kernel = 2.0 * np.pi * DATA_ZH_NORMALISATION[:, None] * legendre * (np.sin(theta) * weights)
    return np.einsum("lq,nqc->lnc", kernel, values)


def zh_ring(profile, curvature, theta_max: float = np.pi) -> np.ndarray:
    """ZH of Penner's ring-geometry transfer, integrated over theta in [0, theta_max].

    Parameters
    ----------
    profile : Profile or str
    curvature : array_like, shape (n,)
        1/mm, in [0, 100].
    theta_max : float
        pi (default) for the whole sphere; pi/2 gives the upper-hemisphere part that a
        hemisphere-only integration (``"seed-mc"``) converges to.

    Returns
    -------
    ndarray, shape (3, n, 3)
    """
    profile_ = _as_profile(profile)
    curvature = _check_curvature(curvature)
    theta_max = real(theta_max, "theta_max", Range(0.0, np.pi, "rad", low_open=True))
    theta, weights = _terminator_rule(theta_max)
    values = _ring_transfer(profile_, np.cos(theta), curvature)
    return _project_zonal(values, theta, weights)


# ----------------------------------------------------------------------------------- seed-mc
def zh_seed_mc(profile, curvature, samples: int = CONSTANT_SEED_MC_SAMPLES, seed: int = 0) -> np.ndarray:
    """The 2017 blog's Monte Carlo ZH over the upper hemisphere only [5]_, shape (3, n, 3).

    Parameters
    ----------
    profile : Profile or str
    curvature : array_like, shape (n,)
        1/mm, in [0, 100].
    samples : int
        Uniform random theta in [0, pi/2] per texel (the blog used 30000).
    seed : int
        Seed of :func:`numpy.random.default_rng`; texel i uses the i-th block of ``samples``
        draws, so results are reproducible.
    """
    profile_ = _as_profile(profile)
    curvature = _check_curvature(curvature)
    samples = _check_samples(samples)
    rng = np.random.default_rng(check_seed(seed))
    grid = np.linspace(0.0, 0.5 * np.pi, _SEED_MC_TABLE)
    table = np.ascontiguousarray(_ring_transfer(profile_, np.cos(grid), curvature))
    step = grid[1] - grid[0]
    weight = 0.5 * np.pi / samples
    kernel_scale = 2.0 * np.pi * DATA_ZH_NORMALISATION[:, None, None] * weight
    result = np.empty((3, curvature.size, 3))
    rows_per_chunk = max(1, _SEED_MC_DRAWS_PER_CHUNK // samples)
    for start in range(0, curvature.size, rows_per_chunk):
        stop = min(start + rows_per_chunk, curvature.size)
        # One call draws the same stream as one call per row: texel i still gets the i-th block.
        theta = rng.uniform(0.0, 0.5 * np.pi, (stop - start, samples))
        result[:, start:stop] = kernel_scale * _sample_moments(table[start:stop], theta, step)
    return result


@jit(nogil=True)
def _sample_moments(table, theta, step):
    """sum_s f(theta_s) P_l(cos theta_s) sin(theta_s) per row, shape (3, r, 3).

    f is read from ``table`` (r, g, 3), samples of the ring D on the uniform grid
    theta = 0, step, ..., by linear interpolation (as :func:`numpy.interp`); theta is (r, s).
    """
    rows, samples = theta.shape
    last = table.shape[1] - 2
    out = np.zeros((3, rows, 3))
    for r in range(rows):
        for s in range(samples):
            angle = theta[r, s]
            cell = min(int(angle / step), last)
            fraction = (angle - cell * step) / step
            mu, sine = math.cos(angle), math.sin(angle)
            legendre = (sine, mu * sine, 0.5 * (3.0 * mu * mu - 1.0) * sine)
            for c in range(3):
                value = table[r, cell, c] + fraction * (table[r, cell + 1, c] - table[r, cell, c])
                for band in range(3):
                    out[band, r, c] += legendre[band] * value
    return out


# ----------------------------------------------------------------------------------- public
def zh_transfer(
    profile, curvature, method: str = "sphere", samples: int = CONSTANT_SEED_MC_SAMPLES, seed: int = 0
) -> np.ndarray:
    """ZH coefficients of the skin's diffuse transfer at given curvatures.

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile or a registry name.
    curvature : array_like, shape (n,)
        kappa = 1 / r in 1/mm, in [0, 100].
    method : {"sphere", "ring", "seed-mc"}
        See the module notes.
    samples, seed : int
        Used by ``"seed-mc"`` only.

    Returns
    -------
    ndarray, shape (3, n, 3)
        z_l [band, curvature, channel], float64, normalised like the clamped cosine.
    """
    method = _check_method(method)
    if method == "sphere":
        return zh_sphere(profile, curvature)
    if method == "ring":
        return zh_ring(profile, curvature)
    return zh_seed_mc(profile, curvature, samples, seed)


def lut_curvatures(width: int, kappa_max: float = 0.5) -> np.ndarray:
    """Curvature at each LUT texel centre, kappa_max (i + 0.5) / width, 1/mm, shape (width,)."""
    return largest_curvature(kappa_max) * (np.arange(texel_count(width, "width", MAXIMUM_WIDTH)) + 0.5) / width


def bake_zh(
    profile,
    width: int,
    kappa_max: float = 0.5,
    method: str = "sphere",
    samples: int = CONSTANT_SEED_MC_SAMPLES,
    seed: int = 0,
) -> np.ndarray:
    """Bake the skin ZH transfer LUT over curvature.

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile or a registry name (``"dEon2007"``, ``"burley-hdrp"``, ...).
    width : int
        Number of curvature texels, 1..8192.
    kappa_max : float
        Curvature at the right edge of the last texel, 1/mm, in (0, 100]; texel i holds
        kappa = kappa_max (i + 0.5) / width. The default 0.5/mm means r >= 2 mm.
    method : {"sphere", "ring", "seed-mc"}
        See the module notes; ``"sphere"`` is exact and takes well under 10 ms at width 256.
    samples, seed : int
        Monte Carlo samples per texel (1..10**7) and seed (0..2**63 - 1), for ``"seed-mc"`` only.

    Returns
    -------
    ndarray, shape (3, width, 3), float32
        [l, i, c] = z_l at curvature i for channel c (linear RGB), normalised like the clamped
        cosine: Lambert is (0.886227, 1.023327, 0.495416).

    Examples
    --------
    >>> lut = bake_zh("dEon2007", 256)
    >>> lut.shape, lut.dtype
    ((3, 256, 3), dtype('float32'))
    """
    curvature = lut_curvatures(width, kappa_max)
    method = _check_method(method)
    if method == "seed-mc":
        samples, seed = _check_samples(samples), check_seed(seed)
    return zh_transfer(profile, curvature, method, samples, seed).astype(np.float32)


def zh_lookup(lut, curvature, kappa_max: float = 0.5) -> np.ndarray:
    """Read a ZH LUT the way a GPU does: linear filtering in u = kappa / kappa_max, clamped.

    Parameters
    ----------
    lut : array_like, shape (3, width, 3)
        As returned by :func:`bake_zh`.
    curvature : array_like, shape (...)
        1/mm, in [0, 100].
    kappa_max : float
        The LUT's kappa_max, 1/mm.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        z_l [..., band, channel], float64, for :func:`dermis.sh.sh_irradiance_zonal`.
    """
    lut = reals(lut, "a ZH LUT", shape=(3, -1, 3))
    curvature = reals(curvature, "curvature", CURVATURE, min_size=0)
    width = lut.shape[1]
    position = np.clip(curvature / largest_curvature(kappa_max) * width - 0.5, 0.0, width - 1.0)
    left = np.minimum(np.floor(position).astype(np.int64), max(width - 2, 0))
    right = np.minimum(left + 1, width - 1)
    t = (position - left)[..., None, None]
    return np.moveaxis(lut[:, left], 0, -2) * (1.0 - t) + np.moveaxis(lut[:, right], 0, -2) * t


def zh_texture_image(lut) -> np.ndarray:
    """Texture data of a ZH LUT: z_l / z_l(Lambert), shape (3, width, 3), float32 (row l = band l)."""
    lut = reals(lut, "a ZH LUT", shape=(3, -1, 3))
    return (lut / DATA_LAMBERT_ZH[:, None, None]).astype(np.float32)


def zh_lut_metadata(
    profile,
    width: int,
    kappa_max: float,
    method: str = "sphere",
    samples: int = CONSTANT_SEED_MC_SAMPLES,
    seed: int = 0,
) -> dict:
    """Sidecar entries describing a ZH LUT texture (:func:`zh_texture_image`), for ``dermis.io``."""
    from dermis.io import texture_axis

    width = texel_count(width, "width", MAXIMUM_WIDTH)
    kappa_max = largest_curvature(kappa_max)
    method = _check_method(method)
    meta = {
        "texture": (
            "skin zonal-harmonic transfer per curvature; texel (row l, col i) = z_l / z_l(Lambert) "
            "for band l at curvature i; multiply by lambert_zh[l] to get z_l, then "
            "E(n) = sum_l sqrt(4 pi / (2l + 1)) z_l sum_m L_lm Y_lm(n) (common_sh.glsl)"
        ),
        "zh_method": method,
        "lambert_zh": DATA_LAMBERT_ZH.tolist(),
        "kappa_max_per_mm": kappa_max,
        "sh_basis": (
            "real SH, order (0,0), (1,-1)=y, (1,0)=z, (1,1)=x, (2,-2)=xy, (2,-1)=yz, (2,0), "
            "(2,1)=xz, (2,2)=x^2-y^2, no Condon-Shortley phase"
        ),
        "axes": [
            texture_axis(
                "curvature", "1/mm", kappa_max * 0.5 / width, kappa_max * (width - 0.5) / width, width, along="u"
            ),
            texture_axis("band", "1", 0.0, 2.0, 3, along="v"),
        ],
        "profile": _as_profile(profile),
    }
    if method == "seed-mc":
        meta |= {"seed_mc_samples": _check_samples(samples), "seed_mc_seed": check_seed(seed)}
    return meta


def write_zh_lut(
    path,
    lut,
    profile,
    kappa_max: float = 0.5,
    method: str = "sphere",
    *,
    format=None,
    samples: int = CONSTANT_SEED_MC_SAMPLES,
    seed: int = 0,
):
    """Write a ZH LUT from :func:`bake_zh` in any ``dermis.io`` output format, with its sidecar.

    The texels hold z_l / z_l(Lambert), row l = band l (see the module notes): a width x 3 RGB
    texture (EXR, PNG 16, KTX2, DDS, .npy), a JSON table or GLSL/HLSL constants. PNG needs values
    in [0, 1], which the ``"sphere"`` method gives (the ring's z_0 exceeds Lambert's: use a float
    format for it). Returns the path written.
    """
    from dermis.io import write_output

    image = zh_texture_image(lut)
    metadata = zh_lut_metadata(profile, image.shape[1], kappa_max, method, samples, seed)
    return write_output(path, image, format, metadata)
