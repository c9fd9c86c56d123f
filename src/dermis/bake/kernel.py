"""Separable subsurface-scattering kernels and Burley disk sample sets for screen-space blurs.

Three kernels, all for a blur of linear HDR diffuse light before tone mapping:

* :func:`bake_kernel` is Jimenez et al.'s separable kernel (SeparableSSS.h ``calculateKernel``):
  the d'Eon red-channel profile without its narrowest Gaussian, stretched per channel by a
  falloff colour and mixed with the unblurred image by a strength colour. With the skin defaults
  it reproduces the kernels shipped in SeparableSSS.h for 11, 17 and 25 taps.
* :func:`kernel_from_profile` is the same layout of taps with weights from any
  :class:`~dermis.profiles.Profile`, offsets in millimetres of skin.
* :func:`burley_disk_samples` is a 2-D sample set in the style of Unity HDRP's Burley SSS:
  radii from the inverse CDF, golden-angle azimuths, and the reciprocal sampling density that
  turns a profile evaluation into an unbiased weight (:func:`burley_disk_weights`).

Kernel layout (the one SeparableSSS.h's ``SSSSBlurPS`` reads): row 0 is the centre tap (offset 0),
rows 1 .. N/2 the negative offsets from the outermost inwards, rows N/2+1 .. N-1 the positive
offsets from the innermost outwards. Columns are (r, g, b weight, offset). A pass computes
``out = k[0].rgb * C(uv) + sum_i k[i].rgb * C(uv + k[i].a * step)``, horizontally then vertically.

Offsets are in millimetres of skin (the unit of the profile's variances, as in the reference code,
where the profile is evaluated at the offset itself). ``SSSSBlurPS`` turns them into texture units
with ``step = sssWidth / (3 tan(fovy / 2) linearDepth) * direction * strengthAlpha``. Texture v spans
the view's height, 2 tan(fovy / 2) linearDepth world units, so one kernel unit is 2 sssWidth / 3
world units: offsets land at their own millimetres for sssWidth = 1.5 mm (in scene units), and
``sssWidth`` also carries the scene's unit and the skin's scale. (The reference applies the same
step horizontally, ignoring the aspect ratio; dermis's pass divides by it.)

References
----------
.. [1] Jimenez, J., Zsolnai, K., Jarabo, A., Freude, C., Auzinger, T., Wu, X.-C., von der Pahlen,
   J., Wimmer, M., Gutierrez, D. (2015). Separable subsurface scattering. Computer Graphics Forum
   34(6), 188-197. Reference code: SeparableSSS.h and SeparableSSS.cpp (``calculateKernel``),
   github.com/iryoku/separable-sss.
.. [2] d'Eon, E., Luebke, D. (2007). Advanced techniques for realistic real-time skin rendering.
   GPU Gems 3, chapter 14, figure 14-13 (the Gaussian variances and red weights).
.. [3] Golubev, E. (2018). Efficient screen-space subsurface scattering using Burley's normalized
   diffusion in real-time. SIGGRAPH Advances in Real-Time Rendering (Unity HDRP's sampling).
.. [4] Vogel, H. (1979). A better way to construct the sunflower head. Mathematical Biosciences
   44, 179-189 (the golden-angle spiral).
"""

from __future__ import annotations

import numpy as np

from dermis.errors import DermisError
from dermis.profiles import Profile
from dermis.profiles import profile as resolve_profile
from dermis.validation import Range, count, real, reals, rgb

#: Default strength colour of the separable kernel (SeparableSSS demo and UE4 SubsurfaceColor) [1]_.
CONSTANT_SEPARABLE_SSS_STRENGTH = (0.48, 0.41, 0.28)

#: Default falloff colour of the separable kernel (SeparableSSS demo and UE4 FalloffColor) [1]_.
CONSTANT_SEPARABLE_SSS_FALLOFF = (1.0, 0.37, 0.3)

#: Variances (mm^2) of the separable profile: d'Eon's skin without its narrowest Gaussian (0.0064),
#: which the reference treats as directly bounced light carried by the strength [1]_ [2]_.
DATA_JIMENEZ2015_VARIANCES = np.array([0.0484, 0.187, 0.567, 1.99, 7.41])

#: Weights of the separable profile: d'Eon's red channel for the variances above [1]_ [2]_.
DATA_JIMENEZ2015_WEIGHTS = np.array([0.100, 0.118, 0.113, 0.358, 0.078])

#: Added to the falloff before it divides the distance, as in the reference code [1]_.
CONSTANT_FALLOFF_EPSILON = 0.001

#: Fewest and most taps accepted. An even count has no tap at offset 0 (the reference then makes
#: the first positive tap the "centre" and the blur drifts sideways), so counts must be odd; more
#: than 255 taps per pass is far past any real-time budget and the uniform-array limits of GLSL ES.
CONSTANT_KERNEL_MIN_SAMPLES = 3
CONSTANT_KERNEL_MAX_SAMPLES = 255

#: Most samples accepted by :func:`burley_disk_samples` (HDRP budgets are 20 / 40 / 80).
CONSTANT_DISK_MAX_SAMPLES = 65536

#: The golden angle pi (3 - sqrt 5) in radians: successive azimuths of a sunflower spiral [4]_.
CONSTANT_GOLDEN_ANGLE = np.pi * (3.0 - np.sqrt(5.0))

#: Share of the widest channel's reflectance inside the default radius of :func:`kernel_from_profile`.
CONSTANT_DEFAULT_RADIUS_ENERGY = 0.99

#: Gauss-Legendre nodes per cell when integrating a 1-D profile over a tap's cell.
_CELL_ORDER = 32


# --------------------------------------------------------------------------------------- checks
def _sample_count(samples, low: int, high: int, what: str) -> int:
    return count(samples, what, low, high)


def _kernel_samples(samples) -> int:
    samples = _sample_count(samples, CONSTANT_KERNEL_MIN_SAMPLES, CONSTANT_KERNEL_MAX_SAMPLES, "kernel sample count")
    if samples % 2 == 0:
        raise DermisError(
            f"kernel sample count must be odd so that one tap sits at offset 0, got {samples}; "
            f"use {samples - 1} or {samples + 1}"
        )
    return samples


#: Accepted strength (share blurred) per channel, falloff (stretch) per channel and kernel radius.
STRENGTH = Range(0.0, 1.0)
FALLOFF = Range(0.0, 1000.0, low_open=True)
KERNEL_RADIUS_MM = Range(1e-4, 1e4, "mm")


def _strength(strength) -> np.ndarray:
    return rgb(strength, "strength", STRENGTH)


def _falloff(falloff) -> np.ndarray:
    return rgb(falloff, "falloff", FALLOFF)


# --------------------------------------------------------------------------------------- layout
def kernel_range(samples: int) -> float:
    """Half-width of the unit kernel in the reference code: 3 above 20 taps, else 2 [1]_."""
    return 3.0 if samples > 20 else 2.0


def kernel_offsets(samples: int) -> np.ndarray:
    """Tap offsets in ascending order, in kernel units, shape (samples,).

    o_i = -R + 2 R i / (N - 1) spaced evenly, then x_i = sign(o_i) o_i^2 / R: quadratic spacing
    that puts taps densely near the centre where the profile is sharp, with R from
    :func:`kernel_range` [1]_.
    """
    samples = _kernel_samples(samples)
    extent = kernel_range(samples)
    even = -extent + np.arange(samples) * (2.0 * extent / (samples - 1))
    return np.sign(even) * even * even / extent


def _trapezoid_widths(offsets: np.ndarray) -> np.ndarray:
    """Half the distance to each neighbour, summed: (|x_i - x_i-1| + |x_i - x_i+1|) / 2."""
    gaps = np.abs(np.diff(offsets))
    widths = np.zeros_like(offsets)
    widths[1:] += 0.5 * gaps
    widths[:-1] += 0.5 * gaps
    return widths


def _centre_first(ascending: np.ndarray) -> np.ndarray:
    """Rows reordered from ascending offsets to the centre-first layout (see module docstring)."""
    middle = ascending.shape[0] // 2
    order = np.concatenate([[middle], np.arange(middle), np.arange(middle + 1, ascending.shape[0])])
    return ascending[order]


def _apply_strength(weights: np.ndarray, strength: np.ndarray) -> np.ndarray:
    """k_0 = lerp(1, k_0, s) and k_i = s k_i: mix the blur with the sharp image [1]_."""
    mixed = weights * strength
    mixed[0] += 1.0 - strength
    return mixed


def _as_kernel(weights_centre_first: np.ndarray, offsets_centre_first: np.ndarray) -> np.ndarray:
    return np.concatenate([weights_centre_first, offsets_centre_first[:, None]], axis=1).astype(np.float32)


# --------------------------------------------------------------------------------------- Jimenez
def separable_profile_Jimenez2015(x, falloff=CONSTANT_SEPARABLE_SSS_FALLOFF) -> np.ndarray:
    """The separable kernel's profile at distance ``x``, per channel, shape (..., 3).

    P_c(x) = sum_k w_k G(v_k, x / (0.001 + falloff_c)) with G(v, r) = exp(-r^2 / 2v) / (2 pi v)
    and (v_k, w_k) from :data:`DATA_JIMENEZ2015_VARIANCES` and :data:`DATA_JIMENEZ2015_WEIGHTS`.

    Parameters
    ----------
    x : array_like, shape (...)
        Distance in kernel units (mm of skin when falloff is 1).
    falloff : array_like, shape (3,)
        Per-channel stretch, in (0, 1000]: a channel's profile is the red one narrowed by this factor.

    Notes
    -----
    The reference code writes 3.14 for pi in G. That factor is common to every term and cancels
    when the kernel is normalised, so the true pi is used here.
    """
    falloff = _falloff(falloff)
    scaled = reals(x, "x", min_size=0)[..., None] / (CONSTANT_FALLOFF_EPSILON + falloff)  # (..., 3)
    variances = DATA_JIMENEZ2015_VARIANCES
    lobes = np.exp(-(scaled[..., None] ** 2) / (2.0 * variances)) / (2.0 * np.pi * variances)  # (..., 3, k)
    return lobes @ DATA_JIMENEZ2015_WEIGHTS


def normalised_kernel(samples: int, falloff=CONSTANT_SEPARABLE_SSS_FALLOFF) -> np.ndarray:
    """Jimenez et al.'s separable kernel before the strength is applied, shape (samples, 4).

    Weights are the profile at each offset times its trapezoid width, divided per channel by their
    sum, so every channel sums to exactly 1 (an energy-conserving blur) [1]_.

    Parameters
    ----------
    samples : int
        Number of taps: odd, 3 .. 255.
    falloff : array_like, shape (3,)
        Per-channel stretch of the profile, in (0, 1000].

    Returns
    -------
    ndarray, shape (samples, 4), float32
        Rows (r, g, b weight, offset), centre tap first (see the module docstring).
    """
    return _as_kernel(*_normalised_weights(samples, falloff))


def _normalised_weights(samples: int, falloff) -> tuple[np.ndarray, np.ndarray]:
    """Centre-first float64 weights (samples, 3), each channel summing to 1, and offsets (samples,)."""
    falloff = _falloff(falloff)
    offsets = kernel_offsets(samples)
    weights = separable_profile_Jimenez2015(offsets, falloff) * _trapezoid_widths(offsets)[:, None]
    weights /= weights.sum(axis=0)
    return _centre_first(weights), _centre_first(offsets)


def bake_kernel(
    samples: int,
    strength=CONSTANT_SEPARABLE_SSS_STRENGTH,
    falloff=CONSTANT_SEPARABLE_SSS_FALLOFF,
) -> np.ndarray:
    """Separable SSS kernel of Jimenez et al. (2015), as SeparableSSS.h ``calculateKernel`` builds it.

    Parameters
    ----------
    samples : int
        Number of taps: odd, 3 .. 255 (the reference ships 11, 17 and 25; its demo uses 17).
    strength : array_like, shape (3,)
        Share of each channel that is blurred, in [0, 1]; the rest stays at the centre tap.
    falloff : array_like, shape (3,)
        Per-channel stretch of the profile, in (0, 1000] (1 = d'Eon's red channel).

    Returns
    -------
    ndarray, shape (samples, 4), float32
        Rows (r, g, b weight, offset in mm of skin), centre tap first. Each channel's weights sum
        to 1.

    Raises
    ------
    DermisError
        If ``samples`` is even, below 3 or above 255, ``strength`` leaves [0, 1] or ``falloff`` is
        not positive.

    Notes
    -----
    After normalisation the centre weight becomes ``lerp(1, k_0, strength)`` and every other weight
    ``strength * k_i`` [1]_.

    Examples
    --------
    >>> kernel = bake_kernel(11)
    >>> kernel.shape, float(kernel[0, 3])
    ((11, 4), 0.0)
    """
    strength = _strength(strength)
    weights, offsets = _normalised_weights(samples, falloff)
    return _as_kernel(_apply_strength(weights, strength), offsets)


# --------------------------------------------------------------------------------------- any profile
def default_radius(profile_) -> float:
    """Default half-width (mm) of :func:`kernel_from_profile`'s kernel.

    The radius inside which 99 % of the widest channel's reflectance exits. A disc of that radius
    lies inside the strip |x| < radius, so the 1-D marginal keeps at least as large a share.
    """
    profile_ = resolve_profile(profile_)
    return float(np.max(profile_.inverse_cdf(CONSTANT_DEFAULT_RADIUS_ENERGY)))


def _cell_integrals(profile_: Profile, edges: np.ndarray) -> np.ndarray:
    """Integrals of the line-integrated profile K over [0, e_0], [e_0, e_1], ..., shape (m, 3).

    ``edges`` ascend from e_0 > 0. Each panel is integrated on its own (no differences of running
    sums, which would lose the tails' relative accuracy). The first panel is integrated with
    x = e_0 s^2, which removes the logarithmic singularity that K has at 0 for profiles with a 1/r
    core (Burley).
    """
    nodes, weights = np.polynomial.legendre.leggauss(_CELL_ORDER)
    nodes, weights = 0.5 * (nodes + 1.0), 0.5 * weights
    first = edges[0] * nodes * nodes
    first_mass = (profile_.line_integrated(first) * (2.0 * edges[0] * nodes)[:, None]).T @ weights
    lo, hi = edges[:-1], edges[1:]
    points = lo[:, None] + (hi - lo)[:, None] * nodes  # (m - 1, q)
    panel = np.einsum("pqc,q->pc", profile_.line_integrated(points), weights) * (hi - lo)[:, None]
    return np.concatenate([first_mass[None, :], panel], axis=0)


def kernel_from_profile(profile_, samples: int, radius_mm: float | None = None, strength=(1.0, 1.0, 1.0)) -> np.ndarray:
    """A separable kernel for any diffusion profile: the reference's tap layout, offsets in mm.

    Parameters
    ----------
    profile_ : Profile or str
        The diffusion profile (or a registered name / profile file).
    samples : int
        Number of taps: odd, 3 .. 255.
    radius_mm : float, optional
        Offset of the outermost taps in mm, in [1e-4, 1e4]; defaults to :func:`default_radius`.
    strength : array_like, shape (3,)
        Share of each channel that is blurred, in [0, 1], applied as in :func:`bake_kernel`.
        The default 1 blurs everything by the profile.

    Returns
    -------
    ndarray, shape (samples, 4), float32
        Rows (r, g, b weight, offset in mm), centre tap first; each channel sums to 1. The profile's
        total reflectance (its colour) is not in the weights: multiply the albedo separately.

    Notes
    -----
    A separable blur applies k(x) k(y). The 1-D kernel used is the profile's 1-D marginal, the
    line-integrated profile K(x) = Int R(sqrt(x^2 + y^2)) dy (:meth:`Profile.line_integrated`),
    normalised. For a single Gaussian this is exact: k(x) k(y) equals R. For anything else (a sum
    of Gaussians included, as in Jimenez et al.'s own kernel) the product has the right marginals,
    so the response to a straight light edge along either blur axis is exact, but the 2-D point
    response is not radially symmetric: with exponential tails such as Burley's, k(x) k(y) falls
    off faster along the diagonals than along the axes (a diamond-shaped point response).

    Each tap's weight is the integral of K over its cell (from the midpoint to its left neighbour to
    the midpoint to its right one; the outer cells end at the outer taps, as the reference
    trapezoid rule's widths do) rather than K at the tap times the width: the same for smooth
    profiles, and finite for Burley's profile, whose K diverges logarithmically at 0.

    Offsets follow :func:`kernel_offsets` scaled so that the outermost taps sit at ``radius_mm``;
    the shader scales them by its width over the linear depth into texture units (see the module
    notes), with a width of 1 meaning the profile's own millimetres.
    """
    profile_ = resolve_profile(profile_)
    samples = _kernel_samples(samples)
    strength = _strength(strength)
    if radius_mm is None:
        radius_mm = float(np.clip(default_radius(profile_), KERNEL_RADIUS_MM.low, KERNEL_RADIUS_MM.high))
    radius_mm = real(radius_mm, "kernel radius_mm", KERNEL_RADIUS_MM)

    offsets = kernel_offsets(samples) * (radius_mm / kernel_range(samples))  # ascending, mm
    middle = samples // 2
    positive = offsets[middle:]  # 0, x_1, ..., radius
    edges = np.concatenate([0.5 * (positive[:-1] + positive[1:]), positive[-1:]])  # (middle + 1,)
    cells = _cell_integrals(profile_, edges)  # centre half-cell, then the positive taps' cells
    half = np.concatenate([2.0 * cells[:1], cells[1:]], axis=0)  # centre cell spans both sides
    weights = np.concatenate([half[:0:-1], half], axis=0)  # ascending offsets
    total = weights.sum(axis=0)
    if not np.all(np.isfinite(total)) or np.any(total <= 0.0):
        raise DermisError("the profile has no energy inside the kernel radius; use a larger radius_mm")
    weights /= total
    return _as_kernel(_apply_strength(_centre_first(weights), strength), _centre_first(offsets))


# --------------------------------------------------------------------------------------- Burley disk
def _sampled_channel(profile_: Profile, channel) -> int:
    if channel is None:
        return int(np.argmax(profile_.inverse_cdf(0.5)))
    return count(channel, "channel (0, 1 or 2 for R, G, B, or None)", 0, 2)


def burley_disk_samples(profile_, count: int, channel: int | None = None) -> np.ndarray:
    """A 2-D importance-sampled disk of taps for a one-pass SSS blur, as Unity HDRP builds it.

    Parameters
    ----------
    profile_ : Profile or str
        The diffusion profile sampled (any family; HDRP uses Burley's).
    count : int
        Number of samples, 1 .. 65536.
    channel : {0, 1, 2}, optional
        Channel whose radial CDF places the radii. Defaults to the widest one (largest median
        radius), the channel that needs the samples furthest out; HDRP does the same.

    Returns
    -------
    ndarray, shape (count, 4), float32
        Rows (x_mm, y_mm, radius_mm, rcp_pdf_mm2). ``radius_i = CDF^-1((i + 0.5) / count)``
        (stratified), azimuth ``i * golden_angle`` (a sunflower spiral [4]_), and ``rcp_pdf`` the
        reciprocal of the sample's density per unit area, ``A_s / R_s(radius)`` for the sampled
        channel s, so that ``sum_i R_c(radius_i) rcp_pdf_i / count`` estimates channel c's total
        reflectance A_c.

    Notes
    -----
    HDRP stores (radius, 1/pdf) and evaluates the profile per channel in the shader, dividing by
    the summed weights; :func:`burley_disk_weights` gives those weights precomputed. Rotate the
    pattern per pixel (and let TAA average) to turn banding into noise [3]_.
    """
    profile_ = resolve_profile(profile_)
    count = _sample_count(count, 1, CONSTANT_DISK_MAX_SAMPLES, "disk sample count")
    channel = _sampled_channel(profile_, channel)
    u = (np.arange(count) + 0.5) / count
    radius = profile_.inverse_cdf(u)[:, channel]
    azimuth = np.arange(count) * CONSTANT_GOLDEN_ANGLE
    area_density = profile_.reflectance(radius)[:, channel] / profile_.total_reflectance()[channel]
    x, y = radius * np.cos(azimuth), radius * np.sin(azimuth)
    samples = np.stack([x, y, radius, 1.0 / area_density], axis=1)
    return samples.astype(np.float32)


def burley_disk_weights(profile_, samples) -> np.ndarray:
    """Per-channel weights of a disk sample set, each channel summing to 1, shape (count, 3).

    w_ci = R_c(radius_i) rcp_pdf_i / sum_j R_c(radius_j) rcp_pdf_j: the normalised Monte Carlo
    weights of :func:`burley_disk_samples` (HDRP normalises the same way at run time) [3]_.

    Parameters
    ----------
    profile_ : Profile or str
        The profile the samples were drawn for.
    samples : array_like, shape (count, 4)
        Output of :func:`burley_disk_samples`.

    Returns
    -------
    ndarray, shape (count, 3), float32
    """
    profile_ = resolve_profile(profile_)
    samples = reals(samples, "disk samples", shape=(-1, 4))
    if samples.shape[0] > CONSTANT_DISK_MAX_SAMPLES or np.any(samples[:, 2:] < 0.0):
        raise DermisError(
            f"disk samples must be at most {CONSTANT_DISK_MAX_SAMPLES} rows (x, y, radius >= 0, rcp_pdf >= 0), "
            "as burley_disk_samples returns"
        )
    weights = profile_.reflectance(samples[:, 2]) * samples[:, 3:4]
    total = weights.sum(axis=0)
    if not np.all(np.isfinite(weights)) or np.any(total <= 0.0):
        raise DermisError("disk samples give no finite positive weight for this profile")
    return (weights / total).astype(np.float32)
