"""Measured diffusion profiles: R(r) per channel given at a table of radii.

Interpolation is log-linear in R (each segment an exponential R_i exp(k (r - r_i)), the shape of
a diffusion tail), or linear where one end of a segment is zero; the profile holds R(r_0) between
r = 0 and the first radius r_0 and is zero beyond the last radius. Both choices keep R
non-negative and continuous, and make every integral exact: the mass of an exponential segment is
Int (r_i + s) e^{k s} ds in closed form, so the CDF, the total reflectance and the transmittance
have no quadrature error. The line integral Int R(sqrt(c^2 + y^2)) dy has no closed form on an
exponential segment; :meth:`Tabulated.line_integrated` substitutes y = c sinh(u), which makes the
integrand c cosh(u) R(c cosh(u)) an entire function of u on each segment, and integrates every
segment with a fixed Gauss-Legendre rule on sub-panels over which the integrand changes by at most
about a factor e, vectorised over all lines at once (the inner disc, where R is constant, is exact).

CSV format (:meth:`Tabulated.from_csv`)
---------------------------------------
UTF-8 text (a byte-order mark is allowed); the first non-comment line is the header
``radius_mm,r,g,b``; every other line holds four numbers: the radius in mm and R(r) for red, green
and blue in 1/mm^2 (exitance per unit area for a unit-power input, linear). Lines starting with
``#`` and blank lines are ignored. Radii must increase (by at least 1e-6 mm a row) from >= 0 to at
most 1000 mm, values must be finite and >= 0, each channel needs a positive value, at least
:data:`MIN_ROWS` rows, and the total reflectance of each channel must lie in [1e-6, 1.05] (scale
relative measurements first).
"""

from __future__ import annotations

import csv
import io
from functools import cached_property

import numpy as np

from dermis.errors import DermisError
from dermis.profiles.base import (
    Profile,
    _blocks,
    _gauss_legendre,
    as_radius,
    as_values,
    check_tolerance,
    profile_name,
)
from dermis.validation import TABLE_RADIUS_MM, TABLE_SPACING_MIN_MM, Range, reals, total_reflectance
from dermis.validation import path as as_path

#: Fewest rows a table may have.
MIN_ROWS = 4

#: Header a profile CSV must start with.
CSV_HEADER = ("radius_mm", "r", "g", "b")

#: Most rows a table may have.
MAX_ROWS = 100_000

#: Values of R a table may hold, 1/mm^2 (a unit-power input spread over 1 um^2 at most).
VALUE_PER_MM2 = Range(0.0, 1e12, "1/mm^2")

#: Gauss-Legendre nodes per sub-panel of the line integral. A sub-panel spans at most 1 in u and
#: at most a factor e in R, so the integrand is within a few e-folds of a polynomial of low degree
#: and 8 nodes (exact to degree 15) reach rounding.
_LINE_ORDER = 8

#: Widest sub-panel of the line integral, in u (y = c sinh u) and in ln R alike.
_LINE_SPAN = 1.0

#: Quadrature points (lines x nodes x channels) evaluated per vectorised block of the line integral.
_LINE_BLOCK = 1_500_000


def _exp_moment0(x: np.ndarray) -> np.ndarray:
    """Int_0^1 e^{x t} dt = expm1(x) / x, stable at x = 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.expm1(x) / x
    return np.where(np.abs(x) < 1e-8, 1.0 + 0.5 * x, out)


def _exp_moment1(x: np.ndarray) -> np.ndarray:
    """Int_0^1 t e^{x t} dt = (e^x (x - 1) + 1) / x^2, by its Taylor series where |x| < 0.1."""
    series = np.zeros_like(x)
    term = np.ones_like(x)
    for n in range(12):  # sum x^n / (n! (n + 2)); 12 terms reach 1e-17 at |x| = 0.1
        series = series + term / (n + 2)
        term = term * x / (n + 1)
    small = np.abs(x) < 0.1
    safe = np.where(small, 1.0, x)
    closed = (np.exp(safe) * (safe - 1.0) + 1.0) / (safe * safe)
    return np.where(small, series, closed)


class Tabulated(Profile):
    """A profile interpolated from a table, for measured data.

    Parameters
    ----------
    radius : array_like, shape (n,)
        Radii in mm, in [0, 1000], each at least 1e-6 mm beyond the one before,
        :data:`MIN_ROWS` <= n <= :data:`MAX_ROWS`.
    values : array_like, shape (n, 3)
        R(r) per RGB channel in 1/mm^2, in [0, 1e12].
    name : str, optional
        Label written into files.

    Notes
    -----
    Ranges: :data:`dermis.validation.TABLE_RADIUS_MM`, :data:`dermis.validation.TABLE_SPACING_MIN_MM`
    (a closer spacing makes the exponential segments' rates overflow), :data:`VALUE_PER_MM2`, and the
    total reflectance per channel in :data:`dermis.validation.ALBEDO`.
    """

    kind = "tabulated"

    def __init__(self, radius, values, name: str = ""):
        radius = reals(radius, "tabulated radii", TABLE_RADIUS_MM, ndim=1)
        values = reals(values, "tabulated values", VALUE_PER_MM2)
        if values.shape != (radius.size, 3):
            raise DermisError(
                f"a tabulated profile needs radii of shape (n,) and values of shape (n, 3), got "
                f"{radius.shape} and {values.shape}"
            )
        if not MIN_ROWS <= radius.size <= MAX_ROWS:
            raise DermisError(f"a tabulated profile needs {MIN_ROWS} to {MAX_ROWS} rows, got {radius.size}")
        spacing = np.diff(radius)
        if np.any(spacing < TABLE_SPACING_MIN_MM):
            row = int(np.argmax(spacing < TABLE_SPACING_MIN_MM)) + 1
            raise DermisError(
                f"tabulated radii must increase by at least {TABLE_SPACING_MIN_MM:g} mm per row: row {row + 1} "
                f"({radius[row]} mm) does not exceed row {row} ({radius[row - 1]} mm) by that"
            )
        if np.any(values.max(axis=0) <= 0):
            raise DermisError("every channel of a tabulated profile needs at least one positive value")
        self.radius = radius
        self.values = values
        self.name = profile_name(name)
        start, stop = values[:-1], values[1:]
        self._exponential = (start > 0) & (stop > 0)  # (n - 1, 3)
        width = np.diff(radius)[:, None]
        ratio = np.divide(stop, start, out=np.ones_like(start), where=self._exponential)
        self._rate = np.log(ratio) / width  # 0 on the linear segments, where the ratio is 1
        self._slope = (stop - start) / width
        segment_mass = self._mass_from_start(np.arange(radius.size - 1)[:, None], width)
        core = np.pi * values[0] * radius[0] ** 2  # the constant disc inside the first radius
        # (n, 3): mass within radius[i]
        self._cumulative = np.concatenate([[core], core + np.cumsum(segment_mass, axis=0)])
        total_reflectance(
            self._cumulative[-1],
            "tabulated profile (R is per unit input power, so 2 pi Int r R dr must be <= 1 "
            "per channel: scale the values)",
        )

    # ----------------------------------------------------------------------------- files
    @classmethod
    def from_csv(cls, path, name: str | None = None) -> Tabulated:
        """Read a ``radius_mm,r,g,b`` CSV (see the module docstring); ``name`` defaults to the stem."""
        from dermis.io.reading import read_input_text

        path = as_path(path, "profile CSV path")
        text = read_input_text(path, "profile CSV")  # size-checked; tolerates the BOM spreadsheets write
        radius, values = parse_csv(text, source=str(path))
        return cls(radius, values, name=path.stem if name is None else name)

    def to_csv(self) -> str:
        """The table as CSV text in the format :meth:`from_csv` reads."""
        lines = [",".join(CSV_HEADER)]
        rows = zip(self.radius.tolist(), self.values.tolist(), strict=True)
        lines += [f"{r!r},{v[0]!r},{v[1]!r},{v[2]!r}" for r, v in rows]
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "name": self.name,
            "radius_mm": self.radius.tolist(),
            "reflectance_rgb_per_mm2": self.values.tolist(),
        }

    @classmethod
    def from_dict(cls, data: dict) -> Tabulated:
        return cls(data["radius_mm"], data["reflectance_rgb_per_mm2"], name=data.get("name", ""))

    # ----------------------------------------------------------------------------- profile
    def breakpoints(self) -> np.ndarray:
        return self.radius.copy()

    def _segment(self, r: np.ndarray) -> np.ndarray:
        """Index of the segment holding each radius (clipped to the table), shape like ``r``."""
        return np.clip(np.searchsorted(self.radius, r, side="right") - 1, 0, self.radius.size - 2)

    def reflectance(self, r) -> np.ndarray:
        r = as_values(r)
        index = self._segment(r)[..., None]  # (..., 1)
        channels = np.arange(3)
        offset = np.clip(r[..., None] - self.radius[index], 0.0, None)  # 0 before the first radius
        start = self.values[index, channels]
        exponential = start * np.exp(self._rate[index, channels] * offset)
        linear = start + self._slope[index, channels] * offset
        inside = np.where(self._exponential[index, channels], exponential, linear)
        return np.where(r[..., None] <= self.radius[-1], inside, 0.0)

    def line_integrated(self, c) -> np.ndarray:
        """Int R(sqrt(c^2 + y^2)) dy over the whole line (1/mm), segment by segment.

        With y = c sinh(u) the integral is 2 Int c cosh(u) R(c cosh(u)) du. Inside the first radius
        R is constant, so that part is 2 R(r_0) sqrt(r_0^2 - c^2) exactly. Every table segment
        beyond c is split into sub-panels no wider than 1 in u and in ln R (how many depends on
        the table alone, since the segment's width in u grows with c up to acosh(r_{i+1} / r_i)),
        and the segment that holds c, whose range in u starts at 0, into equal sub-panels no wider
        than that; each sub-panel gets an 8-node Gauss-Legendre rule.

        Parameters
        ----------
        c : array_like, shape (...)
            Distance of the line from the point of entry, mm (values below 1e-12 mm are raised to
            it, as in :meth:`Profile.line_integrated <dermis.profiles.base.Profile.line_integrated>`).

        Returns
        -------
        ndarray, shape (..., 3)
            Zero for lines beyond the last radius.
        """
        c = np.maximum(as_values(c, "c"), 1e-12)
        flat = c.reshape(-1)
        radius, first = self.radius, self.values[0]
        core = np.sqrt(np.clip(radius[0] ** 2 - flat**2, 0.0, None))
        out = 2.0 * core[:, None] * first
        order = np.argsort(flat, kind="stable")  # blocks of similar c skip the segments inside them
        segment, start, share = self._line_panels
        nodes, weights = _gauss_legendre(_LINE_ORDER)
        per_block = max(1, _LINE_BLOCK // (3 * _LINE_ORDER * segment.size))
        for part in _blocks(flat.size, per_block):
            index = order[part]
            distance = flat[index, None]  # (m, 1)
            keep = radius[segment] > distance.min()  # panels of segments wholly beyond some line
            seg = segment[keep]
            lo, hi = radius[seg], radius[seg + 1]
            u_lo = np.arccosh(np.maximum(lo / distance, 1.0))
            width = np.arccosh(np.maximum(hi / distance, 1.0)) - u_lo  # (m, p)
            width = np.where(lo > distance, width, 0.0)  # the segment holding c is done below
            left = u_lo + width * start[keep]
            step = width * share[keep]
            out[index] += self._line_sum(distance, seg, left, step, nodes, weights)
        out += self._line_near(flat, nodes, weights)
        return out.reshape(c.shape + (3,))

    @cached_property
    def _line_panels(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sub-panels of the segments for lines that pass inside them: the segment (p,) of each,
        and where it starts (p,) and how much it spans (p,) as fractions of the segment's width in u.
        """
        lo, hi = self.radius[:-1], self.radius[1:]
        spread = np.max(np.abs(self._rate), axis=1) * (hi - lo)  # e-folds of R across the segment
        # The most u a segment spans, for a line just inside its start; a segment from r = 0 is
        # never wholly beyond a line (c >= 1e-12 mm), so it needs no panels of this kind.
        stretch = np.arccosh(hi / np.where(lo > 0.0, lo, hi))
        count = np.maximum(np.ceil(np.maximum(stretch, spread) / _LINE_SPAN).astype(int), 1)
        segment = np.repeat(np.arange(lo.size), count)
        rank = np.arange(segment.size) - np.repeat(np.cumsum(count) - count, count)
        return segment, rank / count[segment], 1.0 / count[segment]

    def _line_near(self, flat: np.ndarray, nodes: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """The line integral's part on the segment that holds c (for r_0 <= c < r_last), (m, 3)."""
        radius = self.radius
        out = np.zeros((flat.size, 3))
        (inside,) = np.nonzero((flat >= radius[0]) & (flat < radius[-1]))
        if inside.size == 0:
            return out
        distance = flat[inside, None]
        seg = self._segment(distance)  # (m, 1)
        width = np.arccosh(radius[seg + 1] / distance)  # from u = 0
        spread = np.max(np.abs(self._rate[seg[:, 0]]), axis=1, keepdims=True) * (radius[seg + 1] - distance)
        panels = max(int(np.ceil(float(np.max(np.maximum(width, spread))) / _LINE_SPAN)), 1)
        fraction = np.arange(panels) / panels
        for part in _blocks(inside.size, max(1, _LINE_BLOCK // (3 * _LINE_ORDER * panels))):
            seg_part = np.broadcast_to(seg[part], (seg[part].shape[0], panels))
            left, step = width[part] * fraction, width[part] / panels
            out[inside[part]] = self._line_sum(distance[part], seg_part, left, step, nodes, weights)
        return out

    def _line_sum(self, distance, seg, left, step, nodes, weights) -> np.ndarray:
        """2 Int c cosh(u) R(c cosh(u)) du over sub-panels [left, left + step] of segments ``seg``.

        ``distance`` (m, 1) in mm; ``seg`` (p,) or (m, p); ``left``, ``step`` (m, p). Returns (m, 3).
        """
        u = left[..., None] + step[..., None] * nodes  # (m, p, q)
        r = distance[..., None] * np.cosh(u)
        offset = np.clip(r - self.radius[seg][..., None], 0.0, None)[..., None]  # (m, p, q, 1)
        begin, rate, slope = self._line_terms
        seg = seg[..., None]  # (p, 1) or (m, p, 1): the panel's constants broadcast over the nodes
        # One formula for both kinds: a linear segment has rate 0, an exponential one slope 0 here.
        values = begin[seg] * np.exp(rate[seg] * offset) + slope[seg] * offset  # (m, p, q, 3)
        scale = (2.0 * r) * (step[..., None] * weights)  # dy = r du, and both halves of the line
        return np.matmul(scale.reshape(r.shape[0], 1, -1), values.reshape(r.shape[0], -1, 3))[:, 0]

    @cached_property
    def _line_terms(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per segment (n - 1, 3): R at its start, its rate (0 if linear), its slope (0 if exponential)."""
        return self.values[:-1], self._rate, np.where(self._exponential, 0.0, self._slope)

    def _mass_from_start(self, index: np.ndarray, span: np.ndarray) -> np.ndarray:
        """Int_{r_i}^{r_i + s} 2 pi r R(r) dr inside segment i, exact; index, span shape (..., 3)."""
        channels = np.arange(3)
        r0 = self.radius[index]
        start = self.values[index, channels]
        x = self._rate[index, channels] * span
        exponential = start * span * (r0 * _exp_moment0(x) + span * _exp_moment1(x))
        slope = self._slope[index, channels]
        linear = r0 * start * span + (start + r0 * slope) * span**2 / 2.0 + slope * span**3 / 3.0
        return 2.0 * np.pi * np.where(self._exponential[index, channels], exponential, linear)

    def _mass_within(self, r: np.ndarray) -> np.ndarray:
        """Exact mass within radius r, shape (..., 3) from r of shape (..., 3) (per channel)."""
        r = np.clip(r, 0.0, self.radius[-1])
        index = self._segment(r)
        span = np.clip(r - self.radius[index], 0.0, None)
        core = np.pi * self.values[0] * np.minimum(r, self.radius[0]) ** 2
        ring = self._cumulative[index, np.arange(3)] - self._cumulative[0]
        before = np.where(r > self.radius[0], ring, 0.0)
        return core + before + np.where(r > self.radius[0], self._mass_from_start(index, span), 0.0)

    def total_reflectance(self) -> np.ndarray:
        return self._cumulative[-1].copy()

    def _channel_cdf(self, radius: np.ndarray) -> np.ndarray:
        return self._mass_within(radius) / self.total_reflectance()

    def cdf(self, r) -> np.ndarray:
        r = np.broadcast_to(np.maximum(as_radius(r), 0.0), np.shape(r) + (3,))
        return self._mass_within(r) / self.total_reflectance()

    def support_radius(self, tolerance: float = 1e-9) -> np.ndarray:
        """The smallest table radius beyond which at most ``tolerance`` of A remains, shape (3,)."""
        tolerance = check_tolerance(tolerance)
        remaining = 1.0 - self._cumulative / self._cumulative[-1]  # (n, 3)
        first = np.argmax(remaining <= tolerance, axis=0)
        return self.radius[first]


def parse_csv(text: str, source: str = "profile CSV") -> tuple[np.ndarray, np.ndarray]:
    """Parse ``radius_mm,r,g,b`` CSV text into radii (n,) in mm and values (n, 3) in 1/mm^2.

    Raises
    ------
    DermisError
        Naming the line that is wrong: missing or different header, a row without four numbers.
    """
    if not isinstance(text, str):
        raise DermisError(f"{source}: CSV text must be a str, got {type(text).__name__}")
    rows: list[list[float]] = []
    header_seen = False
    try:
        records = list(enumerate(csv.reader(io.StringIO(text)), start=1))
    except csv.Error as error:
        raise DermisError(f"{source}: malformed CSV: {error}") from None
    for number, fields in records:
        cells = [cell.strip() for cell in fields]
        if not cells or all(cell == "" for cell in cells) or cells[0].startswith("#"):
            continue
        if not header_seen:
            if tuple(cell.lower() for cell in cells) != CSV_HEADER:
                raise DermisError(
                    f"{source}: line {number} must be the header {','.join(CSV_HEADER)}, got {','.join(cells)!r}"
                )
            header_seen = True
            continue
        if len(cells) != 4:
            raise DermisError(f"{source}: line {number} needs 4 numbers (radius_mm,r,g,b), got {len(cells)} fields")
        try:
            rows.append([float(cell) for cell in cells])
        except ValueError:
            raise DermisError(f"{source}: line {number} is not four numbers: {','.join(cells)!r}") from None
    if not header_seen:
        raise DermisError(f"{source}: empty; expected the header {','.join(CSV_HEADER)} and rows")
    if len(rows) < MIN_ROWS:
        raise DermisError(f"{source}: needs at least {MIN_ROWS} rows of data, got {len(rows)}")
    table = np.array(rows)
    bad = ~np.all(np.isfinite(table), axis=1) | np.any(table[:, 1:] < 0, axis=1)
    if np.any(bad):
        row = int(np.argmax(bad)) + 1
        raise DermisError(f"{source}: data row {row} has a value that is not finite or is negative")
    return table[:, 0], table[:, 1:]
