"""The classical dipole diffusion profile (Jensen et al. 2001).

A point of light entering a semi-infinite medium is replaced by a real source at depth z_r below
the surface and a negative, mirrored source at height z_v above it, which together satisfy the
boundary condition of a surface with relative index of refraction eta. Per channel, with
coefficients in 1/mm:

    sigma_t' = sigma_a + sigma_s'            reduced extinction
    alpha'   = sigma_s' / sigma_t'           reduced albedo
    sigma_tr = sqrt(3 sigma_a sigma_t')      effective transport coefficient
    F_dr     = -1.440/eta^2 + 0.710/eta + 0.668 + 0.0636 eta
    A        = (1 + F_dr) / (1 - F_dr)
    z_r      = 1 / sigma_t',   z_v = z_r (1 + 4A/3)
    d_r      = sqrt(r^2 + z_r^2),   d_v = sqrt(r^2 + z_v^2)

    R_d(r) = alpha' / (4 pi) [ z_r (sigma_tr d_r + 1) e^{-sigma_tr d_r} / d_r^3
                             + z_v (sigma_tr d_v + 1) e^{-sigma_tr d_v} / d_v^3 ]

Because d/dd (e^{-s d} / d) = -(s d + 1) e^{-s d} / d^2 and r dr = d dd, every quantity dermis
needs has a closed form: the mass within radius r is
alpha'/2 sum_{z in (z_r, z_v)} (e^{-sigma_tr z} - (z / d) e^{-sigma_tr d}), the total is
alpha'/2 (e^{-sigma_tr z_r} + e^{-sigma_tr z_v}) (the total diffuse reflectance that Jensen et al.
2001 give), and the line integral uses the modified Bessel function K1.

References
----------
.. [1] Jensen, H. W., Marschner, S. R., Levoy, M., Hanrahan, P. (2001). A practical model for
   subsurface light transport. SIGGRAPH 2001. The dipole diffuse reflectance R_d(r), the total
   diffuse reflectance R_d, and the measured skin coefficients (figure 5, table of materials).
.. [2] Groenhuis, R. A. J., Ferwerda, H. A., Ten Bosch, J. J. (1983). Scattering and absorption of
   turbid materials determined from reflection measurements. Applied Optics 22(16). The fit of
   F_dr (valid for eta >= 1) that [1]_ uses.
"""

from __future__ import annotations

import numpy as np

from dermis.profiles.base import Profile, as_radius, as_values, check_tolerance, profile_name
from dermis.validation import DIPOLE_COEFFICIENT_PER_MM, ETA, reals, rgb, total_reflectance

#: Jensen et al. (2001, figure 5) measured skin, "Skin1": reduced scattering sigma_s' (1/mm, RGB).
DATA_JENSEN2001_SKIN1_SIGMA_S_PRIME = np.array([0.74, 0.88, 1.01])
#: Jensen et al. (2001, figure 5) measured skin, "Skin1": absorption sigma_a (1/mm, RGB).
DATA_JENSEN2001_SKIN1_SIGMA_A = np.array([0.032, 0.17, 0.48])
#: Jensen et al. (2001, figure 5) measured skin, "Skin2": reduced scattering sigma_s' (1/mm, RGB).
DATA_JENSEN2001_SKIN2_SIGMA_S_PRIME = np.array([1.09, 1.59, 1.79])
#: Jensen et al. (2001, figure 5) measured skin, "Skin2": absorption sigma_a (1/mm, RGB).
DATA_JENSEN2001_SKIN2_SIGMA_A = np.array([0.013, 0.070, 0.145])

#: Relative index of refraction of the measured skin presets: 1.3, the value Jensen et al. (2001)
#: pair with their measured materials and the low end of the 1.3 to 1.4 usually quoted for skin;
#: build ``Dipole(sigma_a, sigma_s_prime, 1.4)`` for the other end.
CONSTANT_JENSEN2001_SKIN_ETA = 1.3


def diffuse_fresnel_reflectance(eta) -> np.ndarray:
    """F_dr = -1.440/eta^2 + 0.710/eta + 0.668 + 0.0636 eta [2]_, for eta >= 1.

    Parameters
    ----------
    eta : array_like, shape (...)
        Relative index of refraction (medium over outside).

    Returns
    -------
    ndarray, shape (...)
        Average diffuse Fresnel reflectance at the boundary.
    """
    eta = reals(eta, "eta", ETA, min_size=0)
    return -1.440 / eta**2 + 0.710 / eta + 0.668 + 0.0636 * eta


class Dipole(Profile):
    """Jensen et al.'s (2001) dipole diffusion profile for a semi-infinite medium.

    Parameters
    ----------
    sigma_a : array_like, shape (3,) or scalar
        Absorption coefficient per RGB channel, 1/mm, in [1e-3, 1e3].
    sigma_s_prime : array_like, shape (3,) or scalar
        Reduced scattering coefficient sigma_s (1 - g) per channel, 1/mm, in [1e-3, 1e3].
    eta : array_like, shape (3,) or scalar
        Relative index of refraction, in [1, 2] (where the F_dr fit holds).
    name : str, optional
        Label written into files.

    Notes
    -----
    Ranges (:mod:`dermis.validation`): the coefficients in
    :data:`~dermis.validation.DIPOLE_COEFFICIENT_PER_MM` (mean free paths 1 um to 1 m), eta in
    :data:`~dermis.validation.ETA`, and the resulting total reflectance in
    :data:`~dermis.validation.ALBEDO` (at least 1e-6 per channel).

    Transmittance is A (1 - CDF(t)), the light that exits beyond t, as for Burley's profile in
    closed form: the dipole describes a semi-infinite medium and
    has no slab transmission of its own (that needs the multipole of Donner & Jensen 2005).
    """

    kind = "dipole"

    def __init__(self, sigma_a, sigma_s_prime, eta=CONSTANT_JENSEN2001_SKIN_ETA, name: str = ""):
        self.sigma_a = rgb(sigma_a, "dipole sigma_a", DIPOLE_COEFFICIENT_PER_MM)
        self.sigma_s_prime = rgb(sigma_s_prime, "dipole sigma_s'", DIPOLE_COEFFICIENT_PER_MM)
        self.eta = rgb(eta, "dipole eta", ETA)
        self.name = profile_name(name)
        total_reflectance(self.total_reflectance(), "dipole (raise sigma_s' relative to sigma_a)")

    # ----------------------------------------------------------------------------- derived
    @property
    def reduced_extinction(self) -> np.ndarray:
        """sigma_t' = sigma_a + sigma_s', 1/mm, shape (3,)."""
        return self.sigma_a + self.sigma_s_prime

    @property
    def reduced_albedo(self) -> np.ndarray:
        """alpha' = sigma_s' / sigma_t', shape (3,)."""
        return self.sigma_s_prime / self.reduced_extinction

    @property
    def effective_transport(self) -> np.ndarray:
        """sigma_tr = sqrt(3 sigma_a sigma_t'), 1/mm, shape (3,)."""
        return np.sqrt(3.0 * self.sigma_a * self.reduced_extinction)

    @property
    def source_depths(self) -> tuple[np.ndarray, np.ndarray]:
        """(z_r, z_v) in mm, each shape (3,): depth of the real source, height of the virtual one."""
        fresnel = diffuse_fresnel_reflectance(self.eta)
        boundary = (1.0 + fresnel) / (1.0 - fresnel)
        z_r = 1.0 / self.reduced_extinction
        return z_r, z_r * (1.0 + 4.0 * boundary / 3.0)

    # ----------------------------------------------------------------------------- profile
    def reflectance(self, r) -> np.ndarray:
        r = as_radius(r)
        sigma = self.effective_transport
        total = 0.0
        for z in self.source_depths:
            d = np.sqrt(r * r + z * z)
            total = total + z * (sigma * d + 1.0) * np.exp(-sigma * d) / d**3
        return self.reduced_albedo / (4.0 * np.pi) * total

    def total_reflectance(self) -> np.ndarray:
        """alpha'/2 (1 + e^{-4/3 A sqrt(3(1 - alpha'))}) e^{-sqrt(3(1 - alpha'))} [1]_, shape (3,)."""
        sigma = self.effective_transport
        z_r, z_v = self.source_depths
        return 0.5 * self.reduced_albedo * (np.exp(-sigma * z_r) + np.exp(-sigma * z_v))

    def _tail(self, r) -> np.ndarray:
        """Reflected light beyond radius r, alpha'/2 sum_z (z/d) e^{-sigma_tr d}, shape (..., 3)."""
        r = as_radius(r)
        sigma = self.effective_transport
        out = 0.0
        for z in self.source_depths:
            d = np.sqrt(r * r + z * z)
            out = out + z / d * np.exp(-sigma * d)
        return 0.5 * self.reduced_albedo * out

    def transmittance(self, thickness) -> np.ndarray:
        """A (1 - CDF(t)) from the closed-form tail, shape (..., 3) (see the class notes)."""
        return self._tail(np.maximum(as_values(thickness, "thickness"), 0.0))

    def cdf(self, r) -> np.ndarray:
        """Closed form; each source's share e^{-s z} - (z/d) e^{-s d} is taken without cancellation."""
        r = np.maximum(as_radius(r), 0.0)
        sigma = self.effective_transport
        mass = 0.0
        for z in self.source_depths:
            # (z/d) e^{-s (d - z)} = exp(-log1p(r^2/z^2)/2 - s r^2 / (d + z)), so the share is
            # -expm1 of that exponent times e^{-s z}.
            d = np.sqrt(r * r + z * z)
            exponent = -0.5 * np.log1p((r / z) ** 2) - sigma * r * r / (d + z)
            mass = mass - np.exp(-sigma * z) * np.expm1(exponent)
        return 0.5 * self.reduced_albedo * mass / self.total_reflectance()

    def line_integrated(self, c) -> np.ndarray:
        """Closed form alpha'/(2 pi) sum_z z sigma_tr K1(sigma_tr rho) / rho, rho = sqrt(c^2 + z^2).

        From Int (s d + 1) e^{-s d} / d^3 dy = 2 s K1(s rho) / rho along a line at distance rho
        from the source, K1 the modified Bessel function of the second kind; finite at c = 0.
        """
        from scipy.special import (
            k1e,  # imported here: scipy.special would slow `import dermis`
        )

        c = as_radius(c, "c")
        sigma = self.effective_transport
        total = 0.0
        for z in self.source_depths:
            rho = np.sqrt(c * c + z * z)
            total = total + z * sigma * k1e(sigma * rho) * np.exp(-sigma * rho) / rho
        return self.reduced_albedo / (2.0 * np.pi) * total

    def support_radius(self, tolerance: float = 1e-9) -> np.ndarray:
        """Bisection of the closed-form tail; the start uses tail <= 2 e^{-sigma_tr r} / sum."""
        tolerance = check_tolerance(tolerance)
        sigma = self.effective_transport
        z_r, z_v = self.source_depths
        weight = np.exp(-sigma * z_r) + np.exp(-sigma * z_v)
        hi = np.log(2.0 / (tolerance * weight)) / sigma
        lo = np.zeros(3)
        target = tolerance * self.total_reflectance()
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            beyond = np.diagonal(self._tail(mid)) > target
            lo = np.where(beyond, mid, lo)
            hi = np.where(beyond, hi, mid)
        return hi

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "name": self.name,
            "sigma_a_per_mm": self.sigma_a.tolist(),
            "sigma_s_prime_per_mm": self.sigma_s_prime.tolist(),
            "eta": self.eta.tolist(),
        }

    @classmethod
    def from_dict(cls, data: dict) -> Dipole:
        return cls(
            data["sigma_a_per_mm"],
            data["sigma_s_prime_per_mm"],
            data.get("eta", CONSTANT_JENSEN2001_SKIN_ETA),
            name=data.get("name", ""),
        )


def profile_Jensen2001_skin1() -> Dipole:
    """Jensen et al.'s (2001) measured "Skin1", eta = 1.3, registered as ``"jensen-skin1"``."""
    return Dipole(
        DATA_JENSEN2001_SKIN1_SIGMA_A,
        DATA_JENSEN2001_SKIN1_SIGMA_S_PRIME,
        CONSTANT_JENSEN2001_SKIN_ETA,
        name="jensen-skin1",
    )


def profile_Jensen2001_skin2() -> Dipole:
    """Jensen et al.'s (2001) measured "Skin2", eta = 1.3, registered as ``"jensen-skin2"``."""
    return Dipole(
        DATA_JENSEN2001_SKIN2_SIGMA_A,
        DATA_JENSEN2001_SKIN2_SIGMA_S_PRIME,
        CONSTANT_JENSEN2001_SKIN_ETA,
        name="jensen-skin2",
    )
