"""Volume coefficients for a random-walk reference from Burley's parameters (Chiang et al. 2016).

Chiang, Kutz and Burley fitted the single-scattering albedo alpha of a homogeneous isotropic medium
whose multiple-scattering reflectance is a given surface albedo A, and the extinction that makes
its spread match Burley's profile:

    alpha   = 1 - exp(-5.09406 A + 2.61188 A^2 - 4.31805 A^3),
    sigma_t = 1 / (d s(A)),  s(A) = 1.9 - A + 3.5 (A - 0.8)^2,
    sigma_s = alpha sigma_t,  sigma_a = sigma_t - sigma_s.

The distance ``d`` in that formula is the **shape distance** of Burley's profile
R(r) = A (e^{-r/d} + e^{-r/3d}) / (8 pi d r) (what :class:`~dermis.profiles.Burley` stores and Unity
HDRP calls the scattering distance), not the mean free path l = d s(A) from which a profile may have
been built. So sigma_t = 1 / (d s) = 1 / l: the extinction is the inverse mean free path. This reading
was checked with a pencil-beam random walk into an index-matched half-space: with sigma_t = 1 / (d s)
the mean exit distance is (2.3, 2.4, 2.8, 3.7) d at A = (0.3, 0.5, 0.8, 0.95), close to Burley's
2.5 d, while the other reading, sigma_t = 1 / (d s^2), gives (5.8, 4.1, 3.1, 3.8) d.

Profiles that are not Burley's (sums of Gaussians, dipoles, tables) get the Burley profile with the
same total reflectance A and the same mean exit distance (Burley's mean exit distance is 2.5 d),
then the same conversion: an equivalent medium, documented as such wherever it is used.

References
----------
.. [1] Chiang, M. J.-Y., Kutz, P., Burley, B. (2016). Practical and controllable subsurface
   scattering for production path tracing. ACM SIGGRAPH 2016 Talks, article 49. Albedo inversion
   and extinction, section 3 (the fits above).
.. [2] Christensen, P. H., Burley, B. (2015). Approximate reflectance profiles for efficient
   subsurface scattering. Pixar Technical Memo 15-04. Diffuse-transmission fit s(A), eq. 3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dermis.errors import DermisError
from dermis.profiles import Burley
from dermis.profiles import profile as _resolve_profile
from dermis.profiles.base import Profile
from dermis.validation import ALBEDO, ETA, LENGTH_SCALE_MM, REFLECTANCE, Range, real, reals, rgb

#: Scattering and absorption coefficients of a random-walk medium, 1/mm (either may be 0).
MEDIUM_COEFFICIENT_PER_MM = Range(0.0, 1e4, "1/mm")

#: Polynomial coefficients of Chiang et al.'s (2016) albedo inversion, exponent c1 A + c2 A^2 + c3 A^3 [1]_.
DATA_CHIANG2016_ALBEDO_EXPONENT = (-5.09406, 2.61188, -4.31805)

#: Relative refractive index of skin used by the random walk (Jensen et al. 2001 give 1.3 to 1.4).
CONSTANT_SKIN_ETA = 1.4

#: Mean exit distance of Burley's profile in units of its shape distance: Int r R 2 pi r dr / A.
CONSTANT_BURLEY_MEAN_EXIT_DISTANCE = 2.5


def single_scattering_albedo_Chiang2016(surface_albedo) -> np.ndarray:
    """alpha(A) = 1 - exp(-5.09406 A + 2.61188 A^2 - 4.31805 A^3) [1]_.

    Parameters
    ----------
    surface_albedo : array_like, shape (...)
        Multiple-scattering surface albedo A in [0, 1].

    Returns
    -------
    ndarray, shape (...), float64
        Single-scattering albedo sigma_s / sigma_t in [0, 1).
    """
    a = reals(surface_albedo, "surface_albedo", REFLECTANCE, min_size=0)
    c1, c2, c3 = DATA_CHIANG2016_ALBEDO_EXPONENT
    return 1.0 - np.exp(a * (c1 + a * (c2 + a * c3)))


def scaling_Chiang2016(surface_albedo) -> np.ndarray:
    """s(A) = 1.9 - A + 3.5 (A - 0.8)^2: the diffuse-transmission fit that Chiang et al. use [2]_."""
    a = reals(surface_albedo, "surface_albedo", REFLECTANCE, min_size=0)
    return 1.9 - a + 3.5 * (a - 0.8) ** 2


@dataclass(frozen=True)
class Medium:
    """A homogeneous, isotropically scattering medium behind a smooth dielectric boundary.

    Attributes
    ----------
    sigma_s : ndarray, shape (3,)
        Scattering coefficient per RGB channel, 1/mm, >= 0.
    sigma_a : ndarray, shape (3,)
        Absorption coefficient per RGB channel, 1/mm, >= 0; sigma_s + sigma_a > 0.
    eta : float
        Refractive index of the medium relative to the outside, >= 1.
    """

    sigma_s: np.ndarray
    sigma_a: np.ndarray
    eta: float = CONSTANT_SKIN_ETA

    def __post_init__(self):
        sigma_s = rgb(self.sigma_s, "medium sigma_s", MEDIUM_COEFFICIENT_PER_MM)
        sigma_a = rgb(self.sigma_a, "medium sigma_a", MEDIUM_COEFFICIENT_PER_MM)
        if np.any(sigma_s + sigma_a < 1e-3):
            raise DermisError("medium needs sigma_s + sigma_a >= 1e-3 per mm (a mean free path of at most 1 m)")
        eta = real(self.eta, "medium eta", ETA)
        object.__setattr__(self, "sigma_s", sigma_s)
        object.__setattr__(self, "sigma_a", sigma_a)
        object.__setattr__(self, "eta", eta)

    @property
    def sigma_t(self) -> np.ndarray:
        """Extinction coefficient sigma_s + sigma_a, 1/mm, shape (3,)."""
        return self.sigma_s + self.sigma_a

    @property
    def single_scattering_albedo(self) -> np.ndarray:
        """sigma_s / sigma_t, shape (3,)."""
        return self.sigma_s / self.sigma_t


def medium_from_burley_Chiang2016(surface_albedo, shape_distance_mm, eta: float = CONSTANT_SKIN_ETA) -> Medium:
    """The random-walk medium of a Burley profile, by Chiang et al.'s (2016) conversion.

    Parameters
    ----------
    surface_albedo : array_like, shape (3,)
        Burley's A per channel, in [1e-6, 1].
    shape_distance_mm : array_like, shape (3,)
        Burley's shape distance d (mm, in [1e-3, 100]), as stored by :class:`~dermis.profiles.Burley`.
    eta : float
        Relative refractive index of the boundary, in [1, 2].

    Returns
    -------
    Medium
        sigma_t = 1 / (d s(A)); sigma_s = alpha(A) sigma_t; sigma_a = sigma_t - sigma_s.
    """
    albedo = rgb(surface_albedo, "surface albedo", ALBEDO)
    shape = rgb(shape_distance_mm, "shape distance", LENGTH_SCALE_MM)
    eta = real(eta, "eta", ETA)
    sigma_t = 1.0 / (shape * scaling_Chiang2016(albedo))
    sigma_s = single_scattering_albedo_Chiang2016(albedo) * sigma_t
    return Medium(sigma_s=sigma_s, sigma_a=sigma_t - sigma_s, eta=eta)


def equivalent_burley(profile) -> Burley:
    """The Burley profile with the same total reflectance and mean exit distance as ``profile``.

    Parameters
    ----------
    profile : Profile or str

    Returns
    -------
    Burley
        ``profile`` itself when it is a Burley profile; otherwise A = total reflectance and
        d = (Int r R(r) 2 pi r dr / A) / 2.5 per channel.
    """
    profile = _resolve_profile(profile)
    if isinstance(profile, Burley):
        return profile
    albedo = profile.total_reflectance()
    mean_exit = _mean_exit_distance(profile)
    return Burley(
        np.clip(albedo, 1e-12, 1.0),
        mean_exit / CONSTANT_BURLEY_MEAN_EXIT_DISTANCE,
        name=f"burley-equivalent-{profile.name}" if profile.name else "burley-equivalent",
    )


def _mean_exit_distance(profile: Profile) -> np.ndarray:
    """Int r (2 pi r R(r)) dr / A per channel (mm), by Gauss-Legendre on geometric panels."""
    support = float(np.max(profile.support_radius(1e-14)))
    edges = np.concatenate([[0.0], np.geomspace(support * 1e-8, support, 64)])
    nodes, weights = np.polynomial.legendre.leggauss(24)
    nodes, weights = 0.5 * (nodes + 1.0), 0.5 * weights
    lo, width = edges[:-1], np.diff(edges)
    radius = lo[:, None] + width[:, None] * nodes
    density = profile.radial_density(radius)  # (p, q, 3)
    first = np.einsum("pqc,pq,q,p->c", density, radius, weights, width)
    mass = np.einsum("pqc,q,p->c", density, weights, width)
    return first / mass


def medium_from_profile(profile, eta: float = CONSTANT_SKIN_ETA) -> Medium:
    """Random-walk medium for any profile: Chiang et al.'s conversion of :func:`equivalent_burley`.

    Parameters
    ----------
    profile : Profile or str
    eta : float
        Relative refractive index of the boundary (1.4 for skin by default).

    Returns
    -------
    Medium
    """
    burley = equivalent_burley(profile)
    return medium_from_burley_Chiang2016(burley.albedo, burley.shape_distance, eta=eta)
