"""The interface every diffusion profile implements, with numerical defaults.

A diffusion profile R(r) is the radially symmetric exitance, per RGB channel, at distance r (mm)
from a unit-power point of light entering a flat semi-infinite slab. Its integral over the plane,
``Int_0^inf R(r) 2 pi r dr``, is the total diffuse reflectance A (per channel, in [0, 1]).

Subclasses must implement :meth:`Profile.reflectance`, :meth:`Profile.total_reflectance`,
:meth:`Profile.support_radius` and the JSON round trip (:meth:`to_dict`, ``from_dict``). Every other
quantity has a numerical default here that subclasses replace with a closed form where one exists.

Notes
-----
The numerical defaults are composite Gauss-Legendre rules, accurate to about 1e-12 relative for
profiles that are smooth between their :meth:`Profile.breakpoints`:

* radial integrals (:meth:`cdf`, :meth:`transmittance`) use geometric panels (ratio 1.25) from
  1e-9 of the support radius for 1e-30 up to it, so a lobe of any width between those scales is
  resolved;
* the line integral substitutes y = c sinh(u) and splits u into panels no wider than 1, which
  follow the profile's exponential or Gaussian fall-off on a logarithmic scale in r, plus panels
  graded towards u = 0 for lines far out in the tail;
* the inverse CDF is a safeguarded Newton iteration inside the panel that brackets the root.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from functools import cached_property

import numpy as np

from dermis.errors import DermisError
from dermis.validation import Range, describe, real, reals

#: Gauss-Legendre nodes per integration panel of the numerical defaults.
_PANEL_ORDER = 20

#: Ratio between consecutive radial panel edges, and the smallest edge relative to the support.
_RADIAL_RATIO = 1.25
_RADIAL_START = 1e-9

#: Widest panel (in u, where y = c sinh u) of the numerical line integral, and extra panel edges
#: near u = 0: far out in a profile's tail (c much larger than its width w) the integrand near u = 0
#: is about exp(-c u^2 / 2w) or exp(-c^2 u^2 / 2w^2), narrower than a uniform panel.
_LINE_PANEL_WIDTH = 1.0
_LINE_GRADED_EDGES = np.array([0.01, 0.02, 0.05, 0.1, 0.2, 0.5])

#: Fraction of the total reflectance that the line integral may leave beyond its range.
_TAIL_TOLERANCE = 1e-15

#: The same for the radial table, smaller so that thick-slab transmittances keep their relative
#: accuracy down to about 1e-25 of A.
_TABLE_TOLERANCE = 1e-30

#: Points evaluated per vectorised block (bounds the memory of the defaults to a few tens of MB).
_BLOCK = 256


def _gauss_legendre(order: int = _PANEL_ORDER) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, 1]."""
    nodes, weights = np.polynomial.legendre.leggauss(order)
    return 0.5 * (nodes + 1.0), 0.5 * weights


def as_values(x, what: str = "r") -> np.ndarray:
    """Return ``x`` (numbers of any shape, an empty array included) as finite float64.

    Raises
    ------
    DermisError
        For anything that is not real numbers (see :mod:`dermis.validation`), NaN or infinity.
    """
    return reals(x, what, min_size=0)


def as_radius(r, what: str = "r") -> np.ndarray:
    """Return ``r`` as a float64 array with a trailing axis of 1 for channel broadcasting.

    Parameters
    ----------
    r : array_like, shape (...)
        Distances in mm, finite.

    Returns
    -------
    ndarray, shape (..., 1)
    """
    return as_values(r, what)[..., None]


#: Fraction of a profile's light that a tolerance may name: strictly between 0 and 1.
TOLERANCE = Range(0.0, 1.0, low_open=True, high_open=True)


def check_tolerance(tolerance) -> float:
    """Return ``tolerance`` as a float after checking it is a fraction in (0, 1).

    Raises
    ------
    DermisError
        If it is not a real number strictly between 0 and 1.
    """
    return real(tolerance, "tolerance", TOLERANCE)


def profile_name(name) -> str:
    """A profile's label: a string of at most 200 printable characters (it goes into files)."""
    if not isinstance(name, str) or len(name) > 200 or not name.isprintable():
        raise DermisError(f"a profile name must be a string of at most 200 printable characters, got {describe(name)}")
    return name


def as_profile(item, what: str = "profile"):
    """``item`` if it is a :class:`Profile`, else a :class:`DermisError` naming what is expected."""
    if not isinstance(item, Profile):
        raise DermisError(f"{what} must be a dermis profile (dermis.profile(...)), got {describe(item)}")
    return item


def _blocks(size: int, block: int = _BLOCK):
    """Slices that cover ``range(size)`` in blocks of ``block``."""
    for start in range(0, size, block):
        yield slice(start, min(start + block, size))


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

    def breakpoints(self) -> np.ndarray:
        """Radii (mm, shape (k,)) where R(r) is not smooth; the numerical defaults split there.

        Analytic families have none; :class:`~dermis.profiles.tabulated.Tabulated` returns its
        table's radii.
        """
        return np.empty(0)

    # ----------------------------------------------------------------------------- defaults
    def radial_density(self, r) -> np.ndarray:
        """2 pi r R(r): density of exit distance, per mm, shape (..., 3)."""
        r = as_values(r)
        return 2.0 * np.pi * r[..., None] * self.reflectance(r)

    def line_integrated(self, c) -> np.ndarray:
        """Int R(sqrt(c^2 + y^2)) dy over the whole line: what a ring or cylinder sees (1/mm).

        The default substitutes y = c sinh(u), which turns the integrand into the smooth
        ``c cosh(u) R(c cosh(u))`` and removes the 1/r singularity some profiles have at r = 0,
        then integrates u from 0 to acosh((c + r_s) / c), r_s the support radius for 1e-15, on
        panels no wider than 1, graded towards u = 0, that also split at the profile's breakpoints.

        Parameters
        ----------
        c : array_like, shape (...)
            Distance of the line from the point of entry, mm, > 0 (values below 1e-12 mm are
            raised to it).

        Returns
        -------
        ndarray, shape (..., 3)
        """
        c = np.maximum(as_values(c, "c"), 1e-12)
        flat = c.reshape(-1)
        reach = float(np.max(self.support_radius(_TAIL_TOLERANCE)))
        breaks = self.breakpoints()
        nodes, weights = _gauss_legendre()
        out = np.empty((flat.size, 3))
        for part in _blocks(flat.size):
            distance = flat[part, None]  # (m, 1)
            u_max = np.arccosh((distance + reach) / distance)  # (m, 1)
            panels = int(np.ceil(float(np.max(u_max)) / _LINE_PANEL_WIDTH))
            uniform = u_max * np.linspace(0.0, 1.0, panels + 1)  # (m, p + 1)
            # Breakpoints inside the line's reach become panel edges, as do the graded edges; the
            # rest collapse to empty panels at u = 0 or u = u_max.
            split = np.arccosh(np.maximum(breaks[None, :] / distance, 1.0))
            graded = np.broadcast_to(_LINE_GRADED_EDGES, (distance.size, _LINE_GRADED_EDGES.size))
            extra = np.minimum(np.concatenate([split, graded], axis=1), u_max)
            edges = np.sort(np.concatenate([uniform, extra], axis=1), axis=1)
            lo, width = edges[:, :-1], np.diff(edges, axis=1)  # (m, panels)
            u = lo[..., None] + width[..., None] * nodes  # (m, panels, q)
            radius = distance[..., None] * np.cosh(u)
            values = radius[..., None] * self.reflectance(radius)  # (m, panels, q, 3)
            out[part] = 2.0 * np.einsum("mpqc,q,mp->mc", values, weights, width)
        return out.reshape(c.shape + (3,))

    def cdf(self, r) -> np.ndarray:
        """Fraction of the total reflectance that exits within distance ``r`` mm, shape (..., 3)."""
        r = np.maximum(as_values(r), 0.0)
        flat = r.reshape(-1)
        edges, cumulative, _ = self._radial_table
        panel = np.clip(np.searchsorted(edges, flat, side="right") - 1, 0, edges.size - 1)
        start = edges[panel]
        mass = cumulative[panel] + self._panel_mass(start, flat)
        return (mass / self.total_reflectance()).reshape(r.shape + (3,))

    def inverse_cdf(self, u) -> np.ndarray:
        """Radius (mm) at which :meth:`cdf` reaches ``u`` in [0, 1), per channel, shape (..., 3).

        The default finds the panel of the radial table that brackets the root, then runs a
        Newton iteration on :meth:`cdf` safeguarded by bisection, to 1e-13 relative.
        """
        u = np.clip(as_values(u, "u"), 0.0, 1.0 - 1e-15)
        flat = u.reshape(-1)
        edges = self._radial_table[0]
        total = self.total_reflectance()
        table = self.cdf(edges)  # (k + 1, 3), through any closed form the subclass has
        channels = np.arange(3)
        panel = np.stack([np.searchsorted(table[:, ch], flat, side="right") - 1 for ch in channels], axis=1)
        panel = np.clip(panel, 0, edges.size - 2)  # (m, 3)
        lo, hi = edges[panel], edges[panel + 1]
        radius = np.where(flat[:, None] > 0.0, 0.5 * (lo + hi), 0.0)
        for _ in range(100):
            excess = self._channel_cdf(radius) - flat[:, None]
            lo = np.where(excess < 0.0, radius, lo)
            hi = np.where(excess > 0.0, radius, hi)
            slope = self._channel_density(radius) / total
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = radius - excess / slope
            inside = np.isfinite(newton) & (newton > lo) & (newton < hi)
            updated = np.where(inside, newton, 0.5 * (lo + hi))
            settled = np.abs(updated - radius) <= 1e-13 * np.maximum(updated, 1e-300)
            radius = updated
            if np.all(settled | (excess == 0.0)):
                break
        return radius.reshape(u.shape + (3,))

    def transmittance(self, thickness) -> np.ndarray:
        """Light transmitted through a slab of ``thickness`` mm, per channel, shape (..., 3).

        The default is the light that travels further than the thickness, A (1 - CDF(t)), which is
        Christensen & Burley's (2015) transmission for their profile; families with a published
        form of their own override it. It is summed from the far end of the radial table, so thick
        slabs keep their relative accuracy (no 1 - CDF cancellation); it is zero beyond the
        support radius for 1e-30.
        """
        t = np.maximum(as_values(thickness, "thickness"), 0.0)
        flat = t.reshape(-1)
        edges, cumulative, beyond = self._radial_table
        panel = np.clip(np.searchsorted(edges, flat, side="right"), 1, edges.size - 1)  # next edge up
        stop = edges[panel]
        inside = flat < edges[-1]
        mass = np.where(inside[:, None], beyond[panel] + self._panel_mass(np.minimum(flat, stop), stop), 0.0)
        scale = self.total_reflectance() / cumulative[-1]  # the table's total misses <= 1e-30 A
        return (mass * scale).reshape(t.shape + (3,))

    # ----------------------------------------------------------------------------- helpers
    def _channel_cdf(self, radius: np.ndarray) -> np.ndarray:
        """CDF at a per-channel radius array (..., 3): channel c of the result uses radius[..., c]."""
        full = self.cdf(radius)  # (..., 3, 3): [..., i, c] = CDF_c(radius[..., i])
        return np.diagonal(full, axis1=-2, axis2=-1)

    def _channel_density(self, radius: np.ndarray) -> np.ndarray:
        """Radial density at a per-channel radius array (..., 3), channel c at radius[..., c]."""
        return np.diagonal(self.radial_density(radius), axis1=-2, axis2=-1)

    def _panel_mass(self, start: np.ndarray, stop: np.ndarray) -> np.ndarray:
        """Int_start^stop 2 pi r R(r) dr on one Gauss-Legendre panel; (m,) -> (m, 3)."""
        nodes, weights = _gauss_legendre()
        out = np.empty((start.size, 3))
        for part in _blocks(start.size, 16 * _BLOCK):
            lo, width = start[part], stop[part] - start[part]
            density = self.radial_density(lo[:, None] + width[:, None] * nodes)  # (m, q, 3)
            out[part] = width[:, None] * np.einsum("mqc,q->mc", density, weights)
        return out

    @cached_property
    def _radial_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Panel edges (k + 1,) in mm from 0 to the support radius, the mass (k + 1, 3) within each
        edge, and the mass (k + 1, 3) beyond it (summed from the far end, without cancellation).

        Profiles are immutable once built, so the table is computed once per instance.
        """
        reach = float(np.max(self.support_radius(_TABLE_TOLERANCE)))
        count = int(np.ceil(np.log(1.0 / _RADIAL_START) / np.log(_RADIAL_RATIO))) + 1
        geometric = reach * np.geomspace(_RADIAL_START, 1.0, count)
        breaks = self.breakpoints()
        edges = np.unique(np.concatenate([[0.0], geometric, breaks[(breaks > 0) & (breaks < reach)]]))
        mass = self._panel_mass(edges[:-1], edges[1:])
        cumulative = np.concatenate([np.zeros((1, 3)), np.cumsum(mass, axis=0)])
        beyond = np.concatenate([np.cumsum(mass[::-1], axis=0)[::-1], np.zeros((1, 3))])
        return edges, cumulative, beyond

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return f"<{type(self).__name__}{label} A={np.round(self.total_reflectance(), 4).tolist()}>"
