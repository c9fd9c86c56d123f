"""Quadrature building blocks shared by the bakers: composite Gauss-Legendre rules and indefinite
integrals on graded panels.

Three tools cover every integral the bakers need for profiles without a closed form:

* :func:`graded_breaks`: panel ends growing geometrically from 0, which resolve kernels that are
  sharp or log-singular at 0 and wide at once;
* :func:`gauss_legendre_unit`: Gauss-Legendre on [0, 1], optionally with the substitution
  x = (1 - cos(pi s)) / 2, which makes integrands with (x - x0)^(k/2) behaviour at a panel end
  smooth (the sphere's azimuthal closed form has a 3/2-power kink where the terminator starts to
  cut the lit circle);
* :class:`ChebyshevCumulative` tabulates y -> Int_{x0}^{y} g(x) dx (and g itself) for a function
  sampled once, so that integrals over intervals whose ends vary per texel cost a short Chebyshev
  series each instead of new samples of g (the ring's lit interval moves with N.L; its kernel
  does not).

References
----------
.. [1] Trefethen, L. N. (2013). Approximation Theory and Approximation Practice. SIAM. Chebyshev
   interpolation in the points of the first kind (ch. 3) and its convergence for functions
   analytic in a Bernstein ellipse (ch. 8): graded panels keep log and 1/r singularities at 0
   outside every panel's ellipse.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from dermis._jit import jit


@cache
def gauss_legendre_unit(order: int, cosine_substitution: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, 1], shape (order,) each.

    With ``cosine_substitution`` the rule integrates over x = (1 - cos(pi s)) / 2 with s
    Gauss-Legendre on [0, 1]: weights include dx/ds = (pi / 2) sin(pi s).
    """
    nodes, weights = np.polynomial.legendre.leggauss(order)
    s, w = 0.5 * (nodes + 1.0), 0.5 * weights
    if cosine_substitution:
        x = 0.5 * (1.0 - np.cos(np.pi * s))
        w = w * 0.5 * np.pi * np.sin(np.pi * s)
        s = x
    s.setflags(write=False)
    w.setflags(write=False)
    return s, w


@cache
def chebyshev_matrices(order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Chebyshev points of the first kind (n,), and the matrices mapping samples there to the
    Chebyshev coefficients of the interpolant (n, n) and of its antiderivative that vanishes at
    t = -1 (n + 1, n)."""
    angles = np.pi * (np.arange(order) + 0.5) / order
    points = np.cos(angles)
    to_coefficients = (2.0 / order) * np.cos(np.outer(np.arange(order), angles))
    to_coefficients[0] *= 0.5
    integrate = np.zeros((order + 1, order))
    for m in range(order):
        unit = np.zeros(order)
        unit[m] = 1.0
        integrate[:, m] = np.polynomial.chebyshev.chebint(unit, lbnd=-1.0)
    matrix = integrate @ to_coefficients
    for array in (points, to_coefficients, matrix):
        array.setflags(write=False)
    return points, to_coefficients, matrix


class ChebyshevCumulative:
    """y -> Int_{breaks[0]}^{y} g(x) dx for a vector-valued g, from one sampling of g.

    On every panel g is interpolated in ``order`` Chebyshev points of the first kind and the
    interpolant is integrated exactly; panel totals are summed in order, so the result is
    continuous and monotone wherever g >= 0 is well resolved.

    Parameters
    ----------
    func : callable
        ``func(x)`` with x of shape (P, n) (or (R, P, n) with ``scale``) returns shape
        x.shape + (F,).
    breaks : ndarray, shape (P + 1,)
        Increasing panel ends.
    order : int
        Chebyshev points per panel.
    scale : ndarray, shape (R,), optional
        Build R cumulative integrals at once, the r-th on the panels ``breaks * scale[r]``
        (the graded panels of one kernel at R radii); then ``func`` receives all R sets of points
        and queries carry a leading axis of R.
    """

    def __init__(self, func, breaks: np.ndarray, order: int = 16, scale=None):
        breaks = np.asarray(breaks, dtype=np.float64)
        points, to_coefficients, matrix = chebyshev_matrices(order)
        self.breaks = breaks
        self.middle = 0.5 * (breaks[1:] + breaks[:-1])
        self.half = 0.5 * np.diff(breaks)
        self.scale = None if scale is None else np.asarray(scale, dtype=np.float64)
        x = self.middle[:, None] + self.half[:, None] * points  # (P, n)
        half = self.half
        if self.scale is not None:
            x = self.scale[:, None, None] * x
            half = self.scale[:, None] * half
        samples = func(x)  # (..., P, n, F)
        # One matrix product over every panel and function: (n + 1, n) @ (n, ...).
        stacked = np.moveaxis(samples, -2, 0)
        flat = stacked.reshape(order, -1)
        coefficients = (matrix @ flat).reshape((order + 1,) + stacked.shape[1:])
        coefficients = np.moveaxis(coefficients, 0, -2) * half[..., None, None]
        totals = coefficients.sum(axis=-2)  # T_i(1) = 1
        zeros = np.zeros(totals.shape[:-2] + (1, totals.shape[-1]))
        offsets = np.concatenate([zeros, np.cumsum(totals, axis=-2)], axis=-2)
        # Stored with a leading axis of integrals (1 without ``scale``) for the read-back loop.
        self.coefficients = np.ascontiguousarray(coefficients.reshape((-1,) + coefficients.shape[-3:]))
        self.offsets = np.ascontiguousarray(offsets.reshape((-1,) + offsets.shape[-2:]))
        self._samples = (to_coefficients, flat, stacked.shape)
        self._interpolant: np.ndarray | None = None
        self.order = order

    @property
    def interpolant(self) -> np.ndarray:
        """Chebyshev coefficients of g itself on every panel, shape (R or 1, P, n, F): the
        interpolant, for integrands that need g at their own nodes (computed on first use)."""
        if self._interpolant is None:
            to_coefficients, flat, shape = self._samples
            interpolant = np.moveaxis((to_coefficients @ flat).reshape(shape), 0, -2)
            self._interpolant = np.ascontiguousarray(interpolant.reshape((-1,) + interpolant.shape[-3:]))
        return self._interpolant

    @property
    def total(self) -> np.ndarray:
        """Integral over all panels, shape (F,) (or (R, F) with ``scale``)."""
        totals = self.offsets[:, -1, :]
        return totals[0] if self.scale is None else totals

    def __call__(self, y) -> np.ndarray:
        """Cumulative integral at ``y`` (clamped to the panels' range), shape y.shape + (F,).

        With ``scale``, ``y`` has shape (R, ...) and row r is read from the r-th integral.
        """
        y = np.asarray(y, dtype=np.float64)
        if self.scale is not None:
            y = y / self.scale.reshape((-1,) + (1,) * (y.ndim - 1))
        y = np.clip(y, self.breaks[0], self.breaks[-1])
        panel = np.clip(np.searchsorted(self.breaks, y, side="right") - 1, 0, self.half.size - 1)
        t = np.clip((y - self.middle[panel]) / self.half[panel], -1.0, 1.0)
        if self.scale is None:
            which = np.zeros(y.shape, dtype=np.int64)
        else:
            which = np.broadcast_to(np.arange(self.scale.size).reshape((-1,) + (1,) * (y.ndim - 1)), y.shape)
        values = _read_chebyshev(self.coefficients, self.offsets, which.reshape(-1), panel.reshape(-1), t.reshape(-1))
        return values.reshape(y.shape + (self.offsets.shape[-1],))

    def interpolate(self, y) -> np.ndarray:
        """The interpolant of g itself at ``y`` (clamped to the panels' range), shape y.shape + (F,).

        Only without ``scale``: a function that is costly to evaluate is sampled once on the
        panels and read back wherever needed, one short Chebyshev series per query.
        """
        if self.scale is not None:
            raise ValueError("interpolate() reads a table built without scale")
        y = np.clip(np.asarray(y, dtype=np.float64), self.breaks[0], self.breaks[-1])
        panel = np.clip(np.searchsorted(self.breaks, y, side="right") - 1, 0, self.half.size - 1)
        t = np.clip((y - self.middle[panel]) / self.half[panel], -1.0, 1.0)
        no_offsets = np.zeros_like(self.offsets)
        which = np.zeros(y.size, dtype=np.int64)
        values = _read_chebyshev(self.interpolant, no_offsets, which, panel.reshape(-1), t.reshape(-1))
        return values.reshape(y.shape + (self.offsets.shape[-1],))


@jit(nogil=True)
def _read_chebyshev(coefficients, offsets, which, panel, t):
    """offsets[w, p] + sum_i coefficients[w, p, i] T_i(t) per query, by the three-term recurrence."""
    count, functions = t.size, offsets.shape[-1]
    terms = coefficients.shape[2]
    out = np.empty((count, functions))
    chebyshev = np.empty(terms)
    for q in range(count):
        w, p, x = which[q], panel[q], t[q]
        chebyshev[0], chebyshev[1] = 1.0, x
        for i in range(2, terms):
            chebyshev[i] = 2.0 * x * chebyshev[i - 1] - chebyshev[i - 2]
        for f in range(functions):
            # One scalar accumulator per function keeps the sum in a register.
            total = offsets[w, p, f] + coefficients[w, p, 0, f] + coefficients[w, p, 1, f] * x
            for i in range(2, terms):
                total += coefficients[w, p, i, f] * chebyshev[i]
            out[q, f] = total
    return out


def graded_breaks(extent: float, smallest: float = 1e-12, ratio: float = 2.0) -> np.ndarray:
    """Panel ends 0, extent * smallest, ..., extent growing geometrically by about ``ratio``.

    Resolves kernels that are sharp (or log-singular) at 0 and wide at once, whatever their scale.
    """
    count = int(np.ceil(np.log(1.0 / smallest) / np.log(ratio)))
    return np.concatenate([[0.0], extent * np.geomspace(smallest, 1.0, count + 1)])
