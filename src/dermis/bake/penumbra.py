"""Penner's penumbra pre-integration: how scattering softens and reddens a shadow's edge.

A shadow filter (PCF, ESM, ...) gives a penumbra of world width w; inside it the filtered shadow
value p in [0, 1] is the position across the penumbra. Penner & Borshukov (2011) narrow that
penumbra to P' and integrate it against the diffusion profile, so that the lookup returns the
scattered shadow instead of the filtered one:

    S(p, w) = Int P'(p + a / w) K(|a|) da / Int K(|a|) da,

with a the distance across the edge in mm. For a straight edge on flat skin the 2-D profile
convolved with a pattern that varies along one direction is exactly the convolution with the
line-integrated profile K (:meth:`Profile.line_integrated`), which dermis therefore uses (for a
Gaussian sum K is the sum of 1-D Gaussians that Penner's code uses).

The sharpened penumbra is NVIDIA FaceWorks' choice, a smoothstep of a steeper ramp:

    P'(t) = smoothstep(0, 1, (t - 1/2) * sharpening + 1/2),

0 on the shadowed side and 1 on the lit side of a band of width 1/sharpening about the penumbra's
middle (sharpening = 1 keeps the filter's whole ramp, smoothed).

Texture layout, shape (height, width, 3), float32, linear: texel [j, i] holds S at
p = (i + 0.5) / width (u, texel centres) and 1/w = max_inverse_width (j + 0.5) / height in 1/mm
(v; row 0, the first row of an image file, is the widest penumbra). Limits: as 1/w -> 0 (a
penumbra much wider than the scattering) S -> P'(p); as 1/w grows the edge is all scattering and
S -> 1/2 near the middle, with the red channel spreading furthest.

Evaluation: with x = (p + a/w - t0) * sharpening, t0 = 1/2 - 1/(2 sharpening), the smoothstep
3x^2 - 2x^3 is a cubic in a, so S needs only the moments Int a^m K(a) da (m <= 3) between the ends
of the band and the tail beyond it. These are indefinite integrals of the profile alone, sampled
once on graded panels and read back at every texel (:class:`ChebyshevCumulative`), which is exact
for any profile (Burley's log singularity at a = 0 included) and cheap per texel.

References
----------
.. [1] Penner, E., Borshukov, G. (2011). Pre-integrated skin shading. GPU Pro 2, 41-55. The
   shadow (penumbra) pre-integration.
.. [2] Reed, N. (2014). NVIDIA FaceWorks: skin rendering library (SDK and GDC 2014 presentation).
   Shadow LUT with a sharpened penumbra: smoothstep of a steeper ramp, default sharpening 10.
"""

from __future__ import annotations

import numpy as np

from dermis.bake._quadrature import ChebyshevCumulative, graded_breaks
from dermis.errors import DermisError
from dermis.profiles import profile as _lookup_profile
from dermis.validation import Range, real, reals, texel_count

#: FaceWorks' default penumbra sharpening (slope multiplier before the smoothstep).
CONSTANT_FACEWORKS_SHARPENING = 10.0

#: Default largest 1/w on the v axis, 1/mm: penumbras down to 0.5 mm wide.
DEFAULT_MAX_INVERSE_WIDTH = 2.0

#: Largest 1/w accepted, 1/mm: a 1 nm penumbra, far narrower than any scattering profile, where S
#: has long reached its hard-edge limit (the band's cubic coefficients grow like (sharpening / w)^3).
MAXIMUM_INVERSE_WIDTH = 1e6

#: Largest sharpening accepted; the cubic's coefficients grow like sharpening^3.
MAXIMUM_SHARPENING = 1000.0

#: Points evaluated at once (bounds the working memory of the series read-back).
_POINTS_PER_CHUNK = 1 << 16

#: Kernel tail (fraction of the total) the integrator may ignore.
_SUPPORT_TOLERANCE = 1e-13


#: Accepted sharpening (1 keeps the filter's ramp) and inverse penumbra widths (a penumbra at least
#: 1 nm wide), 1/mm.
SHARPENING = Range(1.0, MAXIMUM_SHARPENING)
INVERSE_WIDTH = Range(0.0, MAXIMUM_INVERSE_WIDTH, "1/mm", low_open=True)

#: Positions across the penumbra: the flat ends continue outside [0, 1], up to this far.
POSITION = Range(-1e6, 1e6)


def _check_sharpening(value) -> float:
    return real(value, "sharpening", SHARPENING)


def sharpened_penumbra(t, sharpening: float = CONSTANT_FACEWORKS_SHARPENING) -> np.ndarray:
    """P'(t) = smoothstep(0, 1, (t - 1/2) * sharpening + 1/2), elementwise, float64."""
    sharpening = _check_sharpening(sharpening)
    x = np.clip((reals(t, "t", min_size=0) - 0.5) * sharpening + 0.5, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def evaluate_penumbra(
    profile, position, inverse_width, sharpening: float = CONSTANT_FACEWORKS_SHARPENING
) -> np.ndarray:
    """S(p, 1/w) at arbitrary points.

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile or a name for :func:`dermis.profile`.
    position : array_like, shape (...)
        p, the position across the penumbra (0 shadowed, 1 lit); values outside [0, 1] (up to
        +-1e6) continue the sharpened penumbra's flat ends.
    inverse_width : array_like, shape (...)
        1/w in 1/mm, in (0, 1e6]; broadcast against ``position``.
    sharpening : float
        Slope multiplier of the sharpened penumbra, in [1, 1000].

    Returns
    -------
    ndarray, shape (..., 3), float64
    """
    profile_ = _lookup_profile(profile)
    sharpening = _check_sharpening(sharpening)
    position = reals(position, "position", POSITION, min_size=0)
    inverse_width = reals(inverse_width, "inverse_width", INVERSE_WIDTH, min_size=0)
    try:
        p, q = np.broadcast_arrays(position, inverse_width)
    except ValueError as error:
        raise DermisError(f"position and inverse_width must broadcast together: {error}") from None
    # Below 1e-200 per mm S equals P'(p) to the last bit; the floor keeps 1/q finite.
    q = np.maximum(q, 1e-200)
    moments = _kernel_moments(profile_)
    flat_p, flat_q = p.reshape(-1), q.reshape(-1)
    result = np.empty((flat_p.size, 3))
    for start in range(0, flat_p.size, _POINTS_PER_CHUNK):
        part = slice(start, start + _POINTS_PER_CHUNK)
        result[part] = _penumbra(moments, flat_p[part], flat_q[part], sharpening)
    return result.reshape(p.shape + (3,))


def _kernel_moments(profile_) -> ChebyshevCumulative:
    """Cumulative Int_0^y a^m K(a) da for m = 0..3, per channel (columns 3m..3m+2)."""
    support = float(np.max(profile_.support_radius(_SUPPORT_TOLERANCE)))

    def integrands(a):
        k = profile_.line_integrated(a)  # (P, n, 3)
        return np.concatenate([k * a[..., None] ** m for m in range(4)], axis=-1)

    return ChebyshevCumulative(integrands, graded_breaks(support))


def _penumbra(moments: ChebyshevCumulative, p: np.ndarray, q: np.ndarray, sharpening: float) -> np.ndarray:
    """S at points p (m,), q (m,), shape (m, 3)."""

    def signed(y):  # Int_0^y a^m K da for any sign of y: K is even, so the m-th moment has parity m + 1
        values = moments(np.abs(y)).reshape(y.shape + (4, 3))
        parity = np.where(y < 0.0, -1.0, 1.0)[:, None] ** (np.arange(4) + 1)
        return values * parity[..., None]

    start = 0.5 - 0.5 / sharpening
    slope = sharpening * q  # dx/da
    a0 = (start - p) / q
    a1 = a0 + 1.0 / slope
    upper = signed(a1)
    band = upper - signed(a0)  # (m, 4, 3)
    # x = slope * a + beta on the band; smoothstep = c0 + c1 (slope a) + c2 (slope a)^2 + c3 (slope a)^3
    beta = sharpening * (p - start)
    c = np.stack([3 * beta**2 - 2 * beta**3, 6 * beta - 6 * beta**2, 3 - 6 * beta, np.full_like(beta, -2.0)], axis=-1)
    c *= slope[:, None] ** np.arange(4)
    half_total = moments.total.reshape(4, 3)[0]
    lit_tail = half_total - upper[:, 0]
    result = (np.einsum("mk,mkc->mc", c, band) + lit_tail) / (2.0 * half_total)
    return np.clip(result, 0.0, 1.0)


def bake_penumbra(
    profile,
    width: int,
    height: int,
    max_inverse_width: float = DEFAULT_MAX_INVERSE_WIDTH,
    sharpening: float = CONSTANT_FACEWORKS_SHARPENING,
) -> np.ndarray:
    """Bake Penner's penumbra LUT S(p, 1/w).

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile or a name for :func:`dermis.profile`.
    width, height : int
        Texture size in texels, 1..8192: width along p, height along 1/w.
    max_inverse_width : float
        1/w at the far edge of the last row, 1/mm, in (0, 1e6]; row j holds
        1/w = max_inverse_width (j + 0.5) / height.
    sharpening : float
        FaceWorks' slope multiplier of the sharpened penumbra P', in [1, 1000] (default 10).

    Returns
    -------
    ndarray, shape (height, width, 3), float32
        Linear scattered shadow per RGB channel, in [0, 1], non-decreasing along u.
    """
    width = texel_count(width, "width")
    height = texel_count(height, "height")
    max_inverse_width = real(max_inverse_width, "max_inverse_width", INVERSE_WIDTH)
    sharpening = _check_sharpening(sharpening)
    profile = _lookup_profile(profile)
    p = (np.arange(width) + 0.5) / width
    q = max_inverse_width * (np.arange(height) + 0.5) / height
    grid_p, grid_q = np.meshgrid(p, q)
    table = evaluate_penumbra(profile, grid_p, grid_q, sharpening)
    # S is non-decreasing in p; make the texture exactly so against the ~1e-14 rounding of the tails.
    np.maximum.accumulate(table, axis=1, out=table)
    return np.ascontiguousarray(table, dtype=np.float32)
