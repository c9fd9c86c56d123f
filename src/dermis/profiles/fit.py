"""Fit a non-negative sum of Gaussians to any diffusion profile.

The fit follows d'Eon & Luebke (2007): n 2-D Gaussians G(v, r) = exp(-r^2 / 2v) / (2 pi v) whose
variances v_i are shared by the three channels, with per-channel weights w_ic >= 0, matched to the
radial density r R(r) (proportional to the light that exits at distance r). The weights enter
linearly, so they come from a non-negative least-squares solve (scipy.optimize.nnls) for given
variances; the variances are optimised in log space around that solve (variable projection,
Golub & Pereyra 2003) by scipy.optimize.least_squares, from variances log-spaced between the
profile's own scales.

Objective
---------
sum_c Int_0^{r_max} r (r R_fit,c(r) - r R_c(r))^2 dr / Int_0^{r_max} r (r R_c(r))^2 dr. The extra
factor r tempers the weight that a plain L2 norm puts on r -> 0, where profiles with a 1/r core
(Burley's) have r R(0) > 0 but every Gaussian has r G(v, 0) = 0: no Gaussian sum can follow that
corner, and chasing it spoils the fit elsewhere. The objective is not itself a reported figure.

Error measures
--------------
On [0, r_max], per channel c, integrals by Gauss-Legendre quadrature:

* ``relative_l1[c]`` = Int |r R_fit(r) - r R(r)| dr / Int r R(r) dr: the fraction of the light
  that the fit puts at the wrong distance (the L1 error of the radial density). This is the
  "relative error of r R(r)" that dermis quotes and tests;
* ``relative_l2[c]`` = sqrt(Int (r R_fit - r R)^2 dr / Int (r R)^2 dr);
* ``relative_max[c]`` = max |r R_fit - r R| / max r R over the quadrature nodes (near 1 for
  Burley's profile, because of the corner at r = 0 described above);
* ``total_error[c]`` = (A_fit - A) / A, the relative error of the total reflectance over the whole
  plane (the light beyond r_max included).

What to expect (relative_l1, worst channel): the d'Eon profile is recovered exactly (1e-14) by 6
Gaussians; Jensen's measured skin dipoles fit to under 1% with 6; Burley's HDRP skin over
[0, 3 d_max] needs more because of its 1/r core: about 3.7% with 6, 1.4% with 8, 0.6% with 10.

References
----------
.. [1] d'Eon, E., Luebke, D. (2007). Advanced techniques for realistic real-time skin rendering.
   GPU Gems 3, chapter 14 (sums of Gaussians with shared variances fitted to skin profiles).
.. [2] Golub, G., Pereyra, V. (2003). Separable nonlinear least squares: the variable projection
   method and its applications. Inverse Problems 19(2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, nnls

from dermis.errors import DermisError
from dermis.profiles.base import Profile, _gauss_legendre, as_profile, profile_name
from dermis.profiles.gaussian_sum import GaussianSum
from dermis.validation import GAUSSIAN_VARIANCE_MM2, Range, count, real, reals

#: Fitted range r_max, mm (10 times the largest length scale dermis accepts).
FIT_RANGE_MM = Range(1e-3, 1e4, "mm")

#: Largest budget of objective evaluations.
MAX_EVALUATIONS = 10**6

#: Most Gaussians a fit may use.
MAX_GAUSSIANS = 16

#: Geometric panels of the fit's quadrature: smallest edge relative to r_max, growth ratio.
_FIT_START = 1e-4
_FIT_RATIO = 1.25

#: Gauss-Legendre nodes per panel: fewer while optimising (the Jacobian's size sets the cost),
#: more for the reported errors.
_FIT_ORDER = 10
_REPORT_ORDER = 20


@dataclass(frozen=True)
class FitReport:
    """How well a sum of Gaussians matches a profile (see the module docstring for the measures).

    Attributes
    ----------
    variances : ndarray, shape (n,)
        Fitted variances in mm^2, increasing.
    weights : ndarray, shape (n, 3)
        Fitted weights per RGB channel.
    r_max : float
        Upper end of the fitted range, mm.
    relative_l1, relative_l2, relative_max, total_error : ndarray, shape (3,)
        Error figures per channel over [0, r_max].
    evaluations : int
        Objective evaluations the optimiser used.
    """

    variances: np.ndarray
    weights: np.ndarray
    r_max: float
    relative_l1: np.ndarray
    relative_l2: np.ndarray
    relative_max: np.ndarray
    total_error: np.ndarray
    evaluations: int


def _quadrature(r_max: float, breaks: np.ndarray, order: int = _REPORT_ORDER) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes (k,) and weights (k,) on [0, r_max], panels geometric and at breaks."""
    count = int(np.ceil(np.log(1.0 / _FIT_START) / np.log(_FIT_RATIO))) + 1
    inside = breaks[(breaks > 0) & (breaks < r_max)]
    edges = np.unique(np.concatenate([[0.0], r_max * np.geomspace(_FIT_START, 1.0, count), inside]))
    nodes, weights = _gauss_legendre(order)
    width = np.diff(edges)
    points = (edges[:-1, None] + width[:, None] * nodes).reshape(-1)
    return points, (width[:, None] * weights).reshape(-1)


def _lobes(radius: np.ndarray, variances: np.ndarray) -> np.ndarray:
    """r G(v_i, r), shape (k, n)."""
    v = variances[None, :]
    return radius[:, None] * np.exp(-(radius[:, None] ** 2) / (2.0 * v)) / (2.0 * np.pi * v)


def fit_error(profile: Profile, fitted: Profile, r_max: float) -> dict[str, np.ndarray]:
    """The error figures of ``fitted`` against ``profile`` on [0, r_max] mm.

    Returns
    -------
    dict
        ``relative_l1``, ``relative_l2``, ``relative_max`` and ``total_error``, each shape (3,), as
        defined in the module docstring.
    """
    profile, fitted = as_profile(profile), as_profile(fitted, "fitted")
    r_max = real(r_max, "the error range r_max", FIT_RANGE_MM)
    breaks = np.concatenate([profile.breakpoints(), fitted.breakpoints()])
    radius, weight = _quadrature(r_max, breaks)
    target = radius[:, None] * profile.reflectance(radius)
    model = radius[:, None] * fitted.reflectance(radius)
    difference = model - target
    return {
        "relative_l1": (weight @ np.abs(difference)) / (weight @ np.abs(target)),
        "relative_l2": np.sqrt((weight @ difference**2) / (weight @ target**2)),
        "relative_max": np.max(np.abs(difference), axis=0) / np.max(np.abs(target), axis=0),
        "total_error": fitted.total_reflectance() / profile.total_reflectance() - 1.0,
    }


def _initial_variances(profile: Profile, n: int, r_max: float) -> np.ndarray:
    """n variances log-spaced between the profile's narrowest and widest scales, mm^2.

    The scales are the radii holding 2% of the light in the most compact channel and 95% in the
    widest (the CDF's inverse), squared and halved: a 2-D Gaussian holds 1 - e^{-r^2 / 2v} within r.
    """
    narrow = float(np.min(profile.inverse_cdf(0.02)))
    wide = float(np.max(profile.inverse_cdf(0.95)))
    lo = max(narrow**2 / (2.0 * -np.log1p(-0.02)), (_FIT_START * r_max) ** 2)
    hi = min(wide**2 / (2.0 * -np.log(0.05)), r_max**2)
    if n == 1:
        return np.array([np.sqrt(lo * hi)])
    return np.geomspace(lo, max(hi, 4.0 * lo), n)


def fit_gaussians(
    profile: Profile,
    n: int = 6,
    *,
    r_max: float | None = None,
    initial_variances=None,
    max_evaluations: int = 4000,
    name: str | None = None,
) -> tuple[GaussianSum, FitReport]:
    """Fit ``n`` Gaussians with shared variances and non-negative weights to ``profile``.

    Parameters
    ----------
    profile : Profile
        Any diffusion profile.
    n : int
        Number of Gaussians, 1 to :data:`MAX_GAUSSIANS`.
    r_max : float, optional
        Fitted range [0, r_max] in mm, r_max in [1e-3, 1e4] (:data:`FIT_RANGE_MM`). Defaults to
        the largest channel's radius holding all but 1e-3 of its light
        (``max(profile.support_radius(1e-3))``, at most 1e4 mm).
    initial_variances : array_like, shape (n,), optional
        Starting variances in mm^2, each in [1e-6, 1e4]; by default log-spaced between the
        profile's own scales.
    max_evaluations : int
        Budget of objective evaluations for the optimiser, 1 to 10**6.
    name : str, optional
        Name of the fitted profile; defaults to ``"<profile name>-fit<n>"``.

    Returns
    -------
    fitted : GaussianSum
        The fit, variances increasing.
    report : FitReport
        Its error figures over [0, r_max] (measures defined in the module docstring).

    Notes
    -----
    Deterministic: the start, the quadrature and the optimiser have no randomness.

    Examples
    --------
    >>> import dermis
    >>> fitted, report = fit_gaussians(dermis.profile("dEon2007"), 6)
    >>> bool(report.relative_l1.max() < 1e-6)
    True
    """
    profile = as_profile(profile)
    n = count(n, "the number of Gaussians", 1, MAX_GAUSSIANS)
    max_evaluations = count(max_evaluations, "max_evaluations", 1, MAX_EVALUATIONS)
    if name is not None:
        name = profile_name(name)
    if r_max is None:
        r_max = min(float(np.max(profile.support_radius(1e-3))), FIT_RANGE_MM.high)
    r_max = real(r_max, "the fit range r_max", FIT_RANGE_MM)

    radius, weight = _quadrature(r_max, profile.breakpoints(), _FIT_ORDER)
    root = np.sqrt(weight * radius)[:, None]
    target = root * radius[:, None] * profile.reflectance(radius)  # (k, 3)
    scale = np.linalg.norm(target, axis=0)
    if np.any(scale <= 0):
        raise DermisError("the profile is zero on the fitted range in some channel; enlarge r_max")
    target = target / scale

    if initial_variances is None:
        start = _initial_variances(profile, n, r_max)
    else:
        start = reals(initial_variances, "initial_variances", GAUSSIAN_VARIANCE_MM2).reshape(-1)
        if start.size != n:
            raise DermisError(f"initial_variances must be {n} numbers in {GAUSSIAN_VARIANCE_MM2}, got {start.size}")
    # Variances outside this range cannot be resolved by the quadrature or seen on [0, r_max], or
    # would make a GaussianSum that dermis refuses.
    lower = np.log(max((_FIT_START * r_max) ** 2 / 4.0, GAUSSIAN_VARIANCE_MM2.low))
    upper = np.log(min(4.0 * r_max**2, GAUSSIAN_VARIANCE_MM2.high))
    theta0 = np.clip(np.log(np.sort(start)), lower + 1e-9, upper - 1e-9)

    def solve(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        design = root * _lobes(radius, np.exp(theta))
        weights = np.stack([nnls(design, target[:, ch], maxiter=50 * n)[0] for ch in range(3)], axis=1)
        return weights, (design @ weights - target).reshape(-1, order="F")

    result = least_squares(
        lambda theta: solve(theta)[1],
        theta0,
        bounds=(lower, upper),
        method="trf",
        x_scale=1.0,
        diff_step=1e-7,
        ftol=1e-15,
        xtol=1e-12,
        gtol=1e-15,
        max_nfev=max_evaluations,
    )
    order = np.argsort(result.x)
    theta = result.x[order]
    weights, _ = solve(theta)
    weights = weights * scale  # undo the per-channel normalisation of the target
    variances = np.exp(theta)
    used = np.any(weights > 0, axis=1)
    if not np.any(used):
        raise DermisError("the fit found no positive weight; try another r_max or n")
    fitted = GaussianSum(
        variances[used],
        weights[used],
        name=name if name is not None else f"{profile.name or profile.kind}-fit{n}",
    )
    errors = fit_error(profile, fitted, r_max)
    report = FitReport(
        variances=fitted.variances,
        weights=fitted.weights,
        r_max=r_max,
        evaluations=int(result.nfev),
        **errors,
    )
    return fitted, report
