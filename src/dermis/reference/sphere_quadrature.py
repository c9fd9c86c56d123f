"""The diffusion model's exact answer on a sphere: ground truth for the pre-integrated LUTs and SH.

A sphere of radius rho (mm) is lit by a directional light of unit irradiance. Every surface point Q
receives E(Q) = max(0, N_Q . L) and spreads it over the surface with the 2-D diffusion profile
R(chord) of the flat model. The scattered irradiance at P, normalised by the kernel's own integral
over the sphere (the convention of Penner's LUTs), is

    D(P) = Int_S R(|P - Q|) E(Q) dA_Q / Int_S R(|P - Q|) dA_Q,

and the diffuse radiance that leaves P is ``albedo / pi * D(P)``. D depends only on the angle theta
between N_P and L. With Q at geodesic angle a from P and azimuth b around it (Penner & Borshukov
2011, section "Sphere"): N_Q . L = cos(theta) cos(a) + sin(theta) sin(a) cos(b), the chord is
c = 2 rho sin(a / 2) and dA = rho^2 sin(a) da db = c dc db. The azimuthal integral of
max(0, A + B cos b) has a closed form, which leaves one integral over the chord (written here in c; computed in a):

    D(theta) = Int_0^{2 rho} c R(c) Phi(theta, a(c)) dc / (2 pi Int_0^{2 rho} c R(c) dc).

Numerical method (written for this module, independent of :mod:`dermis.bake`): composite
Gauss-Legendre on panels in the geodesic angle a (not the chord, whose Jacobian is singular at the
antipode), graded geometrically from the kernel's centre to its support radius, with the two kinks
of Phi (a = |pi/2 - theta| and a = pi - |pi/2 - theta|, where the lit part of the azimuth circle
starts or stops being the whole circle or nothing) as extra panel edges, so that each panel sees a
smooth integrand. Under refinement (twice the nodes per panel and twice the panels) the answer
changes by about 1e-9 (at most 3e-9 over the registered profiles and radii from 0.5 to 1000 mm;
see ``tests/reference``).

For images, :func:`sphere_table` tabulates D(theta) on a grid that is dense around the terminator
(theta - pi/2 = w sinh(u), u uniform) and interpolates it with a cubic spline.

Under an SH light probe the kernel is zonal on the sphere, so by the Funk-Hecke theorem each SH band
l of the incident irradiance is multiplied by the band factor s_l = Int K P_l(cos a) dA / Int K dA:
:func:`sphere_band_factors` computes them with the same quadrature.

References
----------
.. [1] Penner, E., Borshukov, G. (2011). Pre-integrated skin shading. GPU Pro 2, pp. 41-55.
   Equation of the ring and its extension to the sphere.
.. [2] Ramamoorthi, R., Hanrahan, P. (2001). An efficient representation for irradiance environment
   maps. SIGGRAPH 2001. Funk-Hecke band factors of a zonal kernel, eq. 7.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from dermis.profiles import profile as _resolve_profile
from dermis.profiles.base import Profile
from dermis.reference.view import sphere_radius
from dermis.validation import Range, count, real, reals

#: Gauss-Legendre nodes per panel used by default.
DEFAULT_ORDER = 16

#: Number of geometrically graded panels in the geodesic angle used by default.
DEFAULT_PANELS = 48

#: Fraction of the kernel's reflectance left beyond the radius at which the integrals stop.
_SUPPORT_TOLERANCE = 1e-15

#: Number of theta values processed at once (bounds the memory to a few tens of MB).
_THETA_CHUNK = 128


def _check_radius(radius_mm) -> float:
    return sphere_radius(radius_mm)


def _check_quadrature(order: int, panels: int) -> None:
    count(order, "quadrature order", 2, 200)
    count(panels, "quadrature panels", 4, 10_000)


def _gauss_legendre_unit(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, 1], shape (order,) each."""
    nodes, weights = np.polynomial.legendre.leggauss(int(order))
    return 0.5 * (nodes + 1.0), 0.5 * weights


def angle_limit(profile: Profile, radius_mm: float) -> float:
    """Largest geodesic angle (rad) the integrals need: pi, or where the kernel's support ends.

    Parameters
    ----------
    profile : Profile
    radius_mm : float
        Sphere radius rho, mm.

    Returns
    -------
    float
        a_max = 2 asin(min(1, c_s / 2 rho)), with c_s the chord at which 1e-15 of the reflectance
        remains.
    """
    support = float(np.max(profile.support_radius(_SUPPORT_TOLERANCE)))
    return 2.0 * float(np.arcsin(min(1.0, support / (2.0 * radius_mm))))


def _base_angle_edges(a_max: float, panels: int) -> np.ndarray:
    """Panel edges 0 < a_max 1e-7 < ... < a_max, geometric so every kernel scale gets panels."""
    return np.concatenate([[0.0], np.geomspace(a_max * 1e-7, a_max, int(panels))])


def azimuthal_lit_integral(a_coef, b_coef) -> np.ndarray:
    """Int_0^{2 pi} max(0, A + B cos b) db in closed form, any broadcastable shapes.

    Parameters
    ----------
    a_coef : array_like
        A = cos(theta) cos(a).
    b_coef : array_like
        B = sin(theta) sin(a), >= 0.

    Returns
    -------
    ndarray
        2 pi A where A >= B; 0 where A <= -B; otherwise 2 (A b0 + B sin b0), b0 = acos(-A / B).
    """
    a_coef, b_coef = np.broadcast_arrays(np.asarray(a_coef, np.float64), np.asarray(b_coef, np.float64))
    partial = np.abs(a_coef) < b_coef
    ratio = np.where(partial, -a_coef / np.where(partial, b_coef, 1.0), 0.0)
    b0 = np.arccos(np.clip(ratio, -1.0, 1.0))
    value_partial = 2.0 * (a_coef * b0 + b_coef * np.sin(b0))
    value_full = np.where(a_coef >= b_coef, 2.0 * np.pi * a_coef, 0.0)
    return np.where(partial, value_partial, value_full)


def _kernel_density(profile: Profile, radius: float, angle: np.ndarray) -> np.ndarray:
    """Kernel mass per unit geodesic angle, Int over azimuth of K dA / da = 2 pi rho^2 sin(a) K.

    With c = 2 rho sin(a/2) and dA = c dc db this is radial_density(c) dc/da, smooth up to a = pi
    (the chord itself has a square-root singularity there, which is why the integrals run in a).
    Shape (..., 3).
    """
    chord = 2.0 * radius * np.sin(0.5 * angle)
    return profile.radial_density(chord) * (radius * np.cos(0.5 * angle))[..., None]


def _chunk_exitance(profile, radius, theta, a_max, base_edges, nodes, weights):
    """Int K E dA / (2 pi) for a 1-D chunk of theta values, shape (n, 3)."""
    # Kinks of Phi in the geodesic angle, clipped into the integration range, become panel edges.
    # Phi is 2 pi A where cos(theta + a) >= 0 and 0 where cos(theta - a) <= 0: in [0, pi] that
    # switches at a = |pi/2 - theta| and at a = pi - |pi/2 - theta|.
    offset = np.abs(0.5 * np.pi - theta)
    kinks = np.stack([offset, np.pi - offset], axis=1)
    kinks = np.minimum(kinks, a_max)
    edges = np.sort(np.concatenate([np.broadcast_to(base_edges, (theta.size, base_edges.size)), kinks], axis=1), axis=1)
    lo, width = edges[:, :-1], np.diff(edges, axis=1)  # (n, p)
    angle = lo[..., None] + width[..., None] * nodes  # (n, p, q)
    cos_t, sin_t = np.cos(theta)[:, None, None], np.sin(theta)[:, None, None]
    lit = azimuthal_lit_integral(cos_t * np.cos(angle), sin_t * np.sin(angle))  # (n, p, q)
    density = _kernel_density(profile, radius, angle)  # (n, p, q, 3)
    return np.einsum("npqc,npq,q,np->nc", density, lit, weights, width) / (2.0 * np.pi)


def _kernel_mass(profile, radius, base_edges, nodes, weights) -> np.ndarray:
    """Int_S K dA per channel (up to the support), shape (3,)."""
    lo, width = base_edges[:-1], np.diff(base_edges)
    angle = lo[:, None] + width[:, None] * nodes
    return np.einsum("pqc,q,p->c", _kernel_density(profile, radius, angle), weights, width)


def scattered_irradiance_sphere(
    profile, radius_mm, theta, order: int = DEFAULT_ORDER, panels: int = DEFAULT_PANELS
) -> np.ndarray:
    """Normalised scattered irradiance D(theta) on a sphere under a directional light, by quadrature.

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile (or a registered name such as ``"dEon2007"``).
    radius_mm : float
        Sphere radius rho in mm, > 0.
    theta : array_like, shape (...)
        Angle between the surface normal and the direction towards the light, radians in [0, pi].
    order, panels : int
        Gauss-Legendre nodes per panel and number of panels (see the module notes).

    Returns
    -------
    ndarray, shape (..., 3), float64
        D in [0, 1] per RGB channel for a light of unit irradiance: 1 means the irradiance of the
        light at normal incidence. Diffuse radiance = albedo / pi * D.

    Notes
    -----
    Exact for the diffusion model up to quadrature error (a few 1e-9 with the defaults); cost is
    about (panels + 2) * order kernel evaluations per theta.
    """
    profile = _resolve_profile(profile)
    radius = _check_radius(radius_mm)
    _check_quadrature(order, panels)
    theta = reals(theta, "theta", Range(0.0, np.pi, "rad"), min_size=0)
    flat = np.clip(theta.reshape(-1), 0.0, np.pi)
    a_max = angle_limit(profile, radius)
    base_edges = _base_angle_edges(a_max, panels)
    nodes, weights = _gauss_legendre_unit(order)
    mass = _kernel_mass(profile, radius, base_edges, nodes, weights)
    out = np.empty((flat.size, 3))
    for start in range(0, flat.size, _THETA_CHUNK):
        chunk = flat[start : start + _THETA_CHUNK]
        out[start : start + chunk.size] = _chunk_exitance(profile, radius, chunk, a_max, base_edges, nodes, weights)
    return (out / mass).reshape(theta.shape + (3,))


def sphere_band_factors(
    profile, radius_mm, max_band: int = 2, order: int = DEFAULT_ORDER, panels: int = DEFAULT_PANELS
) -> np.ndarray:
    """Funk-Hecke band factors s_l of the normalised diffusion kernel on a sphere.

    s_l = Int_S K(|P - Q|) P_l(cos a) dA_Q / Int_S K(|P - Q|) dA_Q, with a the geodesic angle
    between P and Q and P_l the Legendre polynomial. Convolving any function on the sphere with the
    normalised kernel multiplies its SH band l by s_l [2]_.

    Parameters
    ----------
    profile : Profile or str
    radius_mm : float
        Sphere radius in mm, > 0.
    max_band : int
        Highest band l (2 for the usual 9-coefficient SH).
    order, panels : int
        Quadrature controls, as in :func:`scattered_irradiance_sphere`.

    Returns
    -------
    ndarray, shape (max_band + 1, 3), float64
        s_0 = 1, then s_1, s_2, ... per RGB channel, each in (-1, 1].
    """
    profile = _resolve_profile(profile)
    radius = _check_radius(radius_mm)
    _check_quadrature(order, panels)
    max_band = count(max_band, "max_band", 0, 64)
    base_edges = _base_angle_edges(angle_limit(profile, radius), panels)
    nodes, weights = _gauss_legendre_unit(order)
    lo, width = base_edges[:-1], np.diff(base_edges)
    angle = lo[:, None] + width[:, None] * nodes  # (p, q)
    legendre = np.stack(
        [np.polynomial.legendre.Legendre.basis(band)(np.cos(angle)) for band in range(int(max_band) + 1)]
    )
    density = _kernel_density(profile, radius, angle)  # (p, q, 3)
    moments = np.einsum("lpq,pqc,q,p->lc", legendre, density, weights, width)
    return moments / moments[0]


@dataclass(frozen=True)
class SphereTable:
    """D(theta) of one profile on one sphere, tabulated for fast per-pixel evaluation.

    Attributes
    ----------
    radius_mm : float
        Sphere radius.
    theta : ndarray, shape (n,)
        Table abscissae, radians, increasing from 0 to pi, dense around the terminator.
    values : ndarray, shape (n, 3)
        D(theta) per RGB channel (see :func:`scattered_irradiance_sphere`).
    """

    radius_mm: float
    theta: np.ndarray
    values: np.ndarray
    _spline: CubicSpline = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_spline", CubicSpline(self.theta, self.values, axis=0))

    def __call__(self, cos_theta) -> np.ndarray:
        """D at the given cos(theta) = N . L, shape (..., 3), float64."""
        theta = np.arccos(np.clip(np.asarray(cos_theta, dtype=np.float64), -1.0, 1.0))
        return np.clip(self._spline(theta), 0.0, None)


def _terminator_width(profile: Profile, radius: float) -> float:
    """Angular scale (rad) of the finest detail of D: the kernel's small-radius core over rho."""
    core = float(np.min(profile.inverse_cdf(np.array(0.01))))
    return float(np.clip(core / radius, 1e-6, 0.05))


def sphere_table(
    profile, radius_mm, step: float = 0.025, order: int = DEFAULT_ORDER, panels: int = DEFAULT_PANELS
) -> SphereTable:
    """Tabulate D(theta) on a grid graded towards the terminator.

    Parameters
    ----------
    profile : Profile or str
    radius_mm : float
        Sphere radius in mm, > 0.
    step : float
        Step of u in theta = pi/2 + w sinh(u), with w the kernel's core radius over rho: the
        relative spacing near the terminator. The default gives about 400-1200 entries and an
        interpolation error below 1e-7.
    order, panels : int
        Quadrature controls, as in :func:`scattered_irradiance_sphere`.

    Returns
    -------
    SphereTable
    """
    profile = _resolve_profile(profile)
    radius = _check_radius(radius_mm)
    step = real(step, "table step", Range(0.0, 0.2, "rad", low_open=True))
    width = _terminator_width(profile, radius)
    u_end = np.arcsinh(0.5 * np.pi / width)
    u = np.linspace(-u_end, u_end, int(np.ceil(2.0 * u_end / step)) + 1)
    theta = np.clip(0.5 * np.pi + width * np.sinh(u), 0.0, np.pi)
    theta[0], theta[-1] = 0.0, np.pi
    values = scattered_irradiance_sphere(profile, radius, theta, order=order, panels=panels)
    return SphereTable(radius_mm=radius, theta=theta, values=values)
