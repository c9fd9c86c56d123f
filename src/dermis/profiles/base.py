"""The interface every diffusion profile implements, with numerical defaults.

A diffusion profile R(r) is the radially symmetric exitance, per RGB channel, at distance r (mm)
from a unit-power point of light entering a flat semi-infinite slab. Its integral over the plane,
``Int_0^inf R(r) 2 pi r dr``, is the total diffuse reflectance A (per channel, in [0, 1]).

Subclasses must implement :meth:`Profile.reflectance`, :meth:`Profile.total_reflectance`,
:meth:`Profile.support_radius` and the JSON round trip (:meth:`to_dict`, ``from_dict``). Every other
quantity has a numerical default here that subclasses replace with a closed form where one exists.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
import numpy as np

#: Gauss-Legendre order used by the numerical defaults (nodes per integration panel).
_GAUSS_ORDER = 64


def _gauss_legendre(order: int = _GAUSS_ORDER) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, 1]."""
    nodes, weights = np.polynomial.legendre.leggauss(order)
    return 0.5 * (nodes + 1.0), 0.5 * weights


def as_radius(r) -> np.ndarray:
    """Return ``r`` as a float64 array with a trailing axis of 1 for channel broadcasting.

    Parameters
    ----------
    r : array_like, shape (...)
        Distances in mm.

    Returns
    -------
    ndarray, shape (..., 1)
    """
    return np.asarray(r, dtype=np.float64)[..., None]


class Profile(ABC):
    """A per-channel radial diffusion profile.

    Every method takes array input of any shape (...) and returns shape (..., 3), RGB last,
    in float64. Distances are in millimetres.
    """

    #: Short family name written into files ("gaussian_sum", "burley", ...).
    kind: str = ""

    #: Human-readable name (a registry key such as ``"dEon2007"`` or a user's label).
    name: str = ""

    # ----------------------------------------------------------------------------- required
    @abstractmethod
    def reflectance(self, r) -> np.ndarray:
        """R(r): exitance per unit area (1/mm^2) at distance ``r`` mm, shape (..., 3)."""

    @abstractmethod
    def total_reflectance(self) -> np.ndarray:
        """A = Int R(r) 2 pi r dr over the plane, shape (3,)."""

    @abstractmethod
    def support_radius(self, tolerance: float = 1e-9) -> np.ndarray:
        """Radius (mm, per channel, shape (3,)) beyond which at most ``tolerance`` of A remains."""

    @abstractmethod
    def to_dict(self) -> dict:
        """JSON-ready description; ``dermis.profiles.from_dict`` inverts it."""

    # ----------------------------------------------------------------------------- structure
    @property
    def gaussians(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(variances (n,) in mm^2, weights (n, 3)) if the profile is a sum of 2-D Gaussians.

        Bakers use this to take closed-form fast paths; other families return ``None``.
        """
        return None

    # ----------------------------------------------------------------------------- defaults
    def radial_density(self, r) -> np.ndarray:
        """2 pi r R(r): density of exit distance, per mm, shape (..., 3)."""
        r = np.asarray(r, dtype=np.float64)
        return 2.0 * np.pi * r[..., None] * self.reflectance(r)

    def line_integrated(self, c) -> np.ndarray:
        """Int R(sqrt(c^2 + y^2)) dy over the whole line: what a ring or cylinder sees (1/mm).

        The default substitutes y = c sinh(u), which turns the integrand into the smooth
        ``c cosh(u) R(c cosh(u))`` and removes the 1/r singularity some profiles have at r = 0.

        Parameters
        ----------
        c : array_like, shape (...)
            Distance of the line from the point of entry, mm, > 0.

        Returns
        -------
        ndarray, shape (..., 3)
        """
        c = np.maximum(np.asarray(c, dtype=np.float64), 1e-12)
        r_max = float(np.max(self.support_radius(1e-12)))
        nodes, weights = _gauss_legendre()
        u_max = np.arccosh(np.maximum(r_max / c, 1.0 + 1e-12))  # (...)
        u = u_max[..., None] * nodes  # (..., q)
        radius = c[..., None] * np.cosh(u)
        values = radius[..., None] * self.reflectance(radius)  # (..., q, 3)
        return 2.0 * u_max[..., None] * np.einsum("...qc,q->...c", values, weights)

    def cdf(self, r) -> np.ndarray:
        """Fraction of the total reflectance that exits within distance ``r`` mm, shape (..., 3)."""
        r = np.maximum(np.asarray(r, dtype=np.float64), 0.0)
        nodes, weights = _gauss_legendre()
        # Integrate on a geometric panel set so that sharp profiles near 0 are resolved.
        flat = r.reshape(-1)
        edges = flat[:, None] * np.geomspace(1e-6, 1.0, 25)[None, :]
        edges = np.concatenate([np.zeros((flat.size, 1)), edges], axis=1)
        lo, hi = edges[:, :-1], edges[:, 1:]
        points = lo[..., None] + (hi - lo)[..., None] * nodes  # (m, panels, q)
        density = self.radial_density(points)  # (m, panels, q, 3)
        mass = np.einsum("mpqc,q,mp->mc", density, weights, hi - lo)
        return (mass / self.total_reflectance()).reshape(r.shape + (3,))

    def inverse_cdf(self, u) -> np.ndarray:
        """Radius (mm) at which :meth:`cdf` reaches ``u`` in [0, 1), per channel, shape (..., 3).

        The default brackets and bisects the monotone CDF to 1e-10 relative.
        """
        u = np.clip(np.asarray(u, dtype=np.float64), 0.0, 1.0 - 1e-15)
        hi = np.broadcast_to(self.support_radius(1e-12), u.shape + (3,)).copy()
        lo = np.zeros_like(hi)
        target = np.broadcast_to(u[..., None], hi.shape)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            below = self._channel_cdf(mid) < target
            lo = np.where(below, mid, lo)
            hi = np.where(below, hi, mid)
        return 0.5 * (lo + hi)

    def _channel_cdf(self, radius: np.ndarray) -> np.ndarray:
        """CDF at a per-channel radius array (..., 3): channel c of the result uses radius[..., c]."""
        full = self.cdf(radius)  # (..., 3, 3): [..., i, c] = CDF_c(radius[..., i])
        return np.diagonal(full, axis1=-2, axis2=-1)

    def transmittance(self, thickness) -> np.ndarray:
        """Light transmitted through a slab of ``thickness`` mm, per channel, shape (..., 3).

        The default is the light that travels further than the thickness, A (1 - CDF(t)), which is
        Christensen & Burley's (2015) transmission for their profile; families with a published
        form of their own override it.
        """
        return self.total_reflectance() * (1.0 - self.cdf(thickness))

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return f"<{type(self).__name__}{label} A={np.round(self.total_reflectance(), 4).tolist()}>"

