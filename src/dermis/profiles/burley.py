"""Burley's normalised diffusion (Christensen & Burley 2015).

R(r) = A (exp(-r/d) + exp(-r/3d)) / (8 pi d r) per channel, with A the surface albedo (total
diffuse reflectance) and d the shape distance in mm. Everything has a closed form: the CDF, its
inverse, the transmittance and the radial density.

The shape distance comes either directly (Unity HDRP's "scattering distance") or from a mean free
path l and one of the paper's three fits s(A), d = l / s(A).

References
----------
.. [1] Christensen, P. H., Burley, B. (2015). Approximate reflectance profiles for efficient
   subsurface scattering. Pixar Technical Memo 15-04. Profile: eq. 2; fits s(A): eqs. 3, 5, 6;
   CDF and transmission: section 5.
.. [2] Golubev, E. (2018). Efficient screen-space subsurface scattering using Burley's normalized
   diffusion in real-time. SIGGRAPH Advances in Real-Time Rendering. Inverse CDF in closed form
   and the HDRP skin defaults.
"""

from __future__ import annotations

import numpy as np

from dermis.errors import DermisError
from dermis.profiles.base import Profile, as_radius, as_values, check_tolerance, profile_name
from dermis.validation import ALBEDO, LENGTH_SCALE_MM, choice, rgb


def scaling_searchlight_diffuse_mfp(albedo) -> np.ndarray:
    """s(A) = 1.85 - A + 7 |A - 0.8|^3: searchlight configuration, l = diffuse mean free path [1]_ eq. 5."""
    albedo = as_values(albedo, "albedo")
    return 1.85 - albedo + 7.0 * np.abs(albedo - 0.8) ** 3


def scaling_diffuse_transmission_diffuse_mfp(albedo) -> np.ndarray:
    """s(A) = 1.9 - A + 3.5 (A - 0.8)^2: diffuse transmission, l = diffuse mean free path [1]_ eq. 3."""
    albedo = as_values(albedo, "albedo")
    return 1.9 - albedo + 3.5 * (albedo - 0.8) ** 2


def scaling_searchlight_volume_mfp(albedo) -> np.ndarray:
    """s(A) = 3.5 + 100 (A - 0.33)^4: searchlight, l = volume mean free path 1/sigma_t [1]_ eq. 6."""
    albedo = as_values(albedo, "albedo")
    return 3.5 + 100.0 * (albedo - 0.33) ** 4


#: The three published fits of the shape distance's scale s(A), by name.
SCALING_FITS = {
    "searchlight-diffuse-mfp": scaling_searchlight_diffuse_mfp,
    "diffuse-transmission-diffuse-mfp": scaling_diffuse_transmission_diffuse_mfp,
    "searchlight-volume-mfp": scaling_searchlight_volume_mfp,
}

#: Unity HDRP's default skin scattering distance d (mm, RGB) [2]_.
CONSTANT_HDRP_SKIN_SCATTERING_DISTANCE_MM = np.array([0.7569, 0.3216, 0.2])

#: UE4's Burley skin defaults: SurfaceAlbedo (RGB) and MeanFreePathColor x MeanFreePathDistance.
#: UE shows the distance in centimetres in its UI; dermis reads it as mm (see the docs).
CONSTANT_UE4_SKIN_ALBEDO = np.array([0.91058, 0.338275, 0.2718])
CONSTANT_UE4_SKIN_MEAN_FREE_PATH = np.array([1.0, 0.0890, 0.0721]) * 2.6748


class Burley(Profile):
    """Christensen & Burley's normalised diffusion profile.

    Parameters
    ----------
    albedo : array_like, shape (3,) or scalar
        Surface albedo A in [1e-6, 1]: the total diffuse reflectance.
    shape_distance : array_like, shape (3,) or scalar
        d in mm, in [1e-3, 100] (Unity HDRP's "scattering distance").
    name : str, optional
        Label written into files.

    Notes
    -----
    The ranges are :data:`dermis.validation.ALBEDO` and :data:`dermis.validation.LENGTH_SCALE_MM`:
    over them every baker stays finite and accurate at curvatures up to 100/mm; a d of 1e-300 mm
    would underflow every texel to zero, so it is refused.

    See Also
    --------
    Burley.from_mean_free_path : d from a mean free path and one of the paper's fits.
    """

    kind = "burley"

    def __init__(self, albedo, shape_distance, name: str = ""):
        self.albedo = rgb(albedo, "Burley albedo", ALBEDO)
        self.shape_distance = rgb(shape_distance, "Burley shape distance d", LENGTH_SCALE_MM)
        self.name = profile_name(name)

    @classmethod
    def from_mean_free_path(cls, albedo, mean_free_path, fit: str = "searchlight-diffuse-mfp", name: str = ""):
        """Burley profile with d = l / s(A).

        Parameters
        ----------
        albedo : array_like, shape (3,)
            Surface albedo in [1e-6, 1].
        mean_free_path : array_like, shape (3,)
            l in mm: the diffuse mean free path, or the volume mean free path 1/sigma_t for the
            ``"searchlight-volume-mfp"`` fit.
        fit : {"searchlight-diffuse-mfp", "diffuse-transmission-diffuse-mfp", "searchlight-volume-mfp"}
            Which of the paper's fits s(A) to use.

        Notes
        -----
        l and the resulting d = l / s(A) must both lie in [1e-3, 100] mm
        (:data:`dermis.validation.LENGTH_SCALE_MM`).
        """
        fit = choice(fit, "Burley fit", SCALING_FITS)
        albedo = rgb(albedo, "Burley albedo", ALBEDO)
        mean_free_path = rgb(mean_free_path, "Burley mean free path", LENGTH_SCALE_MM)
        shape_distance = mean_free_path / SCALING_FITS[fit](albedo)
        if not np.all(LENGTH_SCALE_MM.contains(shape_distance)):
            raise DermisError(
                f"Burley mean free path {mean_free_path.tolist()} mm gives a shape distance d = l / s(A) of "
                f"{np.round(shape_distance, 6).tolist()} mm, outside {LENGTH_SCALE_MM}; change the mean free path"
            )
        return cls(albedo, shape_distance, name=name)

    def reflectance(self, r) -> np.ndarray:
        r = np.maximum(as_radius(r), 1e-300)
        d = self.shape_distance
        return self.albedo * (np.exp(-r / d) + np.exp(-r / (3.0 * d))) / (8.0 * np.pi * d * r)

    def radial_density(self, r) -> np.ndarray:
        """2 pi r R(r) = A (exp(-r/d) + exp(-r/3d)) / 4d: finite at r = 0, shape (..., 3)."""
        r = as_radius(r)
        d = self.shape_distance
        return self.albedo * (np.exp(-r / d) + np.exp(-r / (3.0 * d))) / (4.0 * d)

    def line_integrated(self, c) -> np.ndarray:
        """A (K0(c/d) + K0(c/3d)) / (4 pi d), K0 the modified Bessel function, shape (..., 3).

        Each exponential of the profile integrates along the line in closed form,
        Int exp(-sqrt(c^2 + y^2)/s) / sqrt(c^2 + y^2) dy = 2 K0(c/s). Diverges logarithmically at
        c = 0; ``c`` below 1e-12 mm is raised to it.
        """
        from scipy.special import (
            k0e,  # imported here: scipy.special would slow `import dermis`
        )

        c = np.maximum(as_radius(c, "c"), 1e-12)
        d = self.shape_distance
        near, far = c / d, c / (3.0 * d)
        bessel = k0e(near) * np.exp(-near) + k0e(far) * np.exp(-far)
        return self.albedo * bessel / (4.0 * np.pi * d)

    def total_reflectance(self) -> np.ndarray:
        return self.albedo.copy()

    def cdf(self, r) -> np.ndarray:
        r = np.maximum(as_radius(r), 0.0)
        d = self.shape_distance
        return 1.0 - 0.25 * np.exp(-r / d) - 0.75 * np.exp(-r / (3.0 * d))

    def inverse_cdf(self, u) -> np.ndarray:
        """Closed-form inverse CDF (Golubev 2018), radius in mm, shape (..., 3)."""
        u = np.clip(as_values(u, "u"), 0.0, 1.0 - 1e-15)[..., None]
        v = 1.0 - u
        g = 1.0 + 4.0 * v * (2.0 * v + np.sqrt(1.0 + 4.0 * v * v))
        cube = np.cbrt(g)
        return 3.0 * np.log((1.0 + cube + 1.0 / cube) / (4.0 * v)) * self.shape_distance

    def support_radius(self, tolerance: float = 1e-9) -> np.ndarray:
        tolerance = check_tolerance(tolerance)
        # 1 - CDF <= exp(-r / 3d) once r > 0, so this radius leaves at most `tolerance`.
        return 3.0 * self.shape_distance * np.log(1.0 / tolerance)

    def transmittance(self, thickness) -> np.ndarray:
        """T(t) = (A / 4)(exp(-t/d) + 3 exp(-t/3d)) [1]_, shape (..., 3)."""
        t = np.maximum(as_radius(thickness, "thickness"), 0.0)
        d = self.shape_distance
        return 0.25 * self.albedo * (np.exp(-t / d) + 3.0 * np.exp(-t / (3.0 * d)))

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "name": self.name,
            "albedo_rgb": self.albedo.tolist(),
            "shape_distance_mm": self.shape_distance.tolist(),
        }

    @classmethod
    def from_dict(cls, data: dict) -> Burley:
        if "shape_distance_mm" in data:
            return cls(data["albedo_rgb"], data["shape_distance_mm"], name=data.get("name", ""))
        return cls.from_mean_free_path(
            data["albedo_rgb"],
            data["mean_free_path_mm"],
            fit=data.get("fit", "searchlight-diffuse-mfp"),
            name=data.get("name", ""),
        )


def profile_Burley2015_HDRP() -> Burley:
    """Unity HDRP's default skin: A = 1, d = (0.7569, 0.3216, 0.2) mm, registered as ``"burley-hdrp"``."""
    return Burley(1.0, CONSTANT_HDRP_SKIN_SCATTERING_DISTANCE_MM, name="burley-hdrp")


def profile_Burley2015_UE4() -> Burley:
    """UE4's Burley skin defaults through the searchlight diffuse-mfp fit, registered as ``"burley-ue4"``."""
    return Burley.from_mean_free_path(CONSTANT_UE4_SKIN_ALBEDO, CONSTANT_UE4_SKIN_MEAN_FREE_PATH, name="burley-ue4")
