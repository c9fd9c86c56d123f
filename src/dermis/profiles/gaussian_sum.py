"""Sum-of-Gaussians diffusion profiles (d'Eon & Luebke 2007).

Each term is the 2-D normalised Gaussian G(v, r) = exp(-r^2 / 2v) / (2 pi v), so a term's weight is
its share of the total reflectance and every quantity has a closed form.

References
----------
.. [1] d'Eon, E., Luebke, D. (2007). Advanced techniques for realistic real-time skin rendering.
   GPU Gems 3, chapter 14. Table of variances and weights: figure 14-13.
.. [2] Jimenez, J., Whelan, D., Sundstedt, V., Gutierrez, D. (2010). Real-time realistic skin
   translucency. IEEE Computer Graphics and Applications 30(4). Transmittance, equation 4.
"""

from __future__ import annotations

import numpy as np

from dermis.errors import DermisError
from dermis.profiles.base import Profile, as_radius, check_tolerance, profile_name
from dermis.validation import GAUSSIAN_VARIANCE_MM2, REFLECTANCE, reals, total_reflectance

#: Most terms a Gaussian sum may have.
MAX_TERMS = 64

#: d'Eon & Luebke 2007 skin: variances in mm^2, shape (6,). Source: GPU Gems 3, fig. 14-13.
DATA_DEON2007_VARIANCES = np.array([0.0064, 0.0484, 0.187, 0.567, 1.99, 7.41])

#: d'Eon & Luebke 2007 skin: weights per variance (rows) and RGB channel (columns), shape (6, 3).
#: Each column sums to 1. Source: GPU Gems 3, fig. 14-13.
DATA_DEON2007_WEIGHTS = np.array(
    [
        [0.233, 0.455, 0.649],
        [0.100, 0.336, 0.344],
        [0.118, 0.198, 0.000],
        [0.113, 0.007, 0.007],
        [0.358, 0.004, 0.000],
        [0.078, 0.000, 0.000],
    ]
)


class GaussianSum(Profile):
    """R(r) = sum_i w_i G(v_i, r), with variances shared by the channels.

    Parameters
    ----------
    variances : array_like, shape (n,)
        Variances v_i in mm^2, each in [1e-6, 1e4], 1 <= n <= 64.
    weights : array_like, shape (n, 3)
        Weight of each Gaussian per RGB channel, in [0, 1]. A channel's weights sum to its total
        reflectance, which must lie in [1e-6, 1].
    name : str, optional
        Label written into files.

    Notes
    -----
    The ranges are :data:`dermis.validation.GAUSSIAN_VARIANCE_MM2` (standard deviations from 1 um
    to 100 mm, where every baker stays accurate) and :data:`dermis.validation.ALBEDO`.
    """

    kind = "gaussian_sum"

    def __init__(self, variances, weights, name: str = ""):
        variances = reals(variances, "Gaussian variances", GAUSSIAN_VARIANCE_MM2).reshape(-1)
        weights = reals(weights, "Gaussian weights", REFLECTANCE)
        if weights.ndim == 1:
            weights = np.repeat(weights[:, None], 3, axis=1)
        if variances.size > MAX_TERMS:
            raise DermisError(f"a Gaussian sum takes at most {MAX_TERMS} variances, got {variances.size}")
        if weights.shape != (variances.size, 3):
            raise DermisError(
                f"weights must have shape ({variances.size}, 3) to match {variances.size} "
                f"variances, got {weights.shape}"
            )
        total_reflectance(weights.sum(axis=0), "Gaussian sum (the weights of each channel add up to it)")
        self.variances = variances
        self.weights = weights
        self.name = profile_name(name)

    @property
    def gaussians(self) -> tuple[np.ndarray, np.ndarray]:
        return self.variances, self.weights

    def reflectance(self, r) -> np.ndarray:
        r2 = as_radius(r) ** 2  # (..., 1)
        lobes = np.exp(-r2 / (2.0 * self.variances)) / (2.0 * np.pi * self.variances)  # (..., n)
        return lobes @ self.weights

    def line_integrated(self, c) -> np.ndarray:
        """Sum of 1-D Gaussians exp(-c^2 / 2v) / sqrt(2 pi v), shape (..., 3)."""
        c2 = as_radius(c, "c") ** 2
        lobes = np.exp(-c2 / (2.0 * self.variances)) / np.sqrt(2.0 * np.pi * self.variances)
        return lobes @ self.weights

    def total_reflectance(self) -> np.ndarray:
        return self.weights.sum(axis=0)

    def cdf(self, r) -> np.ndarray:
        r2 = as_radius(r) ** 2
        inside = -np.expm1(-r2 / (2.0 * self.variances))
        return (inside @ self.weights) / self.total_reflectance()

    def support_radius(self, tolerance: float = 1e-9) -> np.ndarray:
        tolerance = check_tolerance(tolerance)
        # 1 - CDF of the widest lobe with weight in a channel is exp(-r^2 / 2v).
        used = self.weights > 0
        widest = np.max(np.where(used, self.variances[:, None], 0.0), axis=0)
        return np.sqrt(2.0 * widest * np.log(1.0 / tolerance))

    def transmittance(self, thickness) -> np.ndarray:
        """Jimenez et al. (2010, eq. 4): T(d) = sum_i w_i exp(-d^2 / v_i), shape (..., 3).

        Notes
        -----
        This is the published real-time form, which uses v_i where the 2-D Gaussian's own tail
        would use 2 v_i; it is what SSSSTransmittance evaluates. ``A (1 - CDF)`` from
        :class:`Profile` gives the other convention.
        """
        d2 = as_radius(thickness, "thickness") ** 2
        return np.exp(-d2 / self.variances) @ self.weights

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "name": self.name,
            "variances_mm2": self.variances.tolist(),
            "weights_rgb": self.weights.tolist(),
        }

    @classmethod
    def from_dict(cls, data: dict) -> GaussianSum:
        return cls(data["variances_mm2"], data["weights_rgb"], name=data.get("name", ""))


def profile_dEon2007() -> GaussianSum:
    """d'Eon & Luebke's (2007) six-Gaussian skin profile, registered as ``"dEon2007"``."""
    return GaussianSum(DATA_DEON2007_VARIANCES, DATA_DEON2007_WEIGHTS, name="dEon2007")
