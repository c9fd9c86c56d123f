"""Error metrics between a model image and a reference image of the sphere.

All metrics look only at pixels on the sphere (the view's mask) and take linear images of the
normalised scattered irradiance (:mod:`dermis.reference.ground_truth`).

* ``rmse`` and ``max_abs``: over every masked pixel and RGB channel, on the linear values.
* ``mean_de2000``: the mean over masked pixels of the CIEDE2000 colour difference of the two
  images as they are displayed: each is multiplied by the albedo, passed through :func:`tone_map`,
  read as sRGB (D65), converted to CIE XYZ and CIE L*a*b* (D65 white), and compared with
  ``colour.delta_E(..., method="CIE 2000")`` (colour-science). A difference of about 1 is just
  noticeable side by side.

:func:`tone_map` is deliberately simple so that it can be reproduced anywhere: scale by the
exposure, clip to [0, 1], encode with the sRGB transfer function (IEC 61966-2-1). Clipping means
that differences in over-exposed regions do not count in ``mean_de2000``.

References
----------
.. [1] Sharma, G., Wu, W., Dalal, E. N. (2005). The CIEDE2000 color-difference formula:
   implementation notes, supplementary test data, and mathematical observations. Color Research
   and Application 30(1), 21-30.
.. [2] IEC 61966-2-1:1999. Default RGB colour space - sRGB.
"""

from __future__ import annotations

import numpy as np

from dermis.errors import DermisError
from dermis.io.srgb import srgb_encode
from dermis.validation import REFLECTANCE, Range, real, reals, rgb

#: Accepted exposure (a linear scale) and linear image values.
EXPOSURE = Range(0.0, 1e6, low_open=True)
IMAGE_VALUE = Range(-1e30, 1e30)

#: Exposure used by :func:`tone_map` unless told otherwise.
DEFAULT_EXPOSURE = 1.0


def tone_map(image, exposure: float = DEFAULT_EXPOSURE) -> np.ndarray:
    """Display encoding shared by the metrics and the report: sRGB(clip(exposure * image, 0, 1)).

    Parameters
    ----------
    image : array_like, shape (..., 3)
        Linear RGB (Rec.709 primaries).
    exposure : float
        Linear scale applied first, in (0, 1e6].

    Returns
    -------
    ndarray, shape (..., 3), float64
        sRGB-encoded values in [0, 1]; multiply by 255 (or 65535) and round for an image file.
    """
    exposure = real(exposure, "exposure", EXPOSURE)
    image = reals(image, "image", IMAGE_VALUE, min_size=0)
    if image.ndim == 0 or image.shape[-1] != 3:
        raise DermisError(f"image must have shape (..., 3) (RGB last), got {image.shape}")
    return srgb_encode(np.clip(image * exposure, 0.0, 1.0))


def lab_from_display(encoded) -> np.ndarray:
    """CIE L*a*b* (D65 white) of sRGB-encoded display values, shape (..., 3)."""
    import colour

    white = colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["D65"]
    xyz = colour.sRGB_to_XYZ(np.asarray(encoded, dtype=np.float64), apply_cctf_decoding=True)
    return colour.XYZ_to_Lab(xyz, white)


def delta_e2000(image, reference, albedo=(1.0, 1.0, 1.0), exposure: float = DEFAULT_EXPOSURE) -> np.ndarray:
    """Per-pixel CIEDE2000 between two linear images after ``albedo`` and :func:`tone_map`.

    Parameters
    ----------
    image, reference : array_like, shape (..., 3)
        Linear normalised scattered irradiance.
    albedo : array_like, shape (3,)
        Linear albedo multiplied into both before display.
    exposure : float

    Returns
    -------
    ndarray, shape (...), float64
    """
    import colour

    albedo = rgb(albedo, "albedo", REFLECTANCE)
    image = reals(image, "image", IMAGE_VALUE, min_size=0)
    reference = reals(reference, "reference", IMAGE_VALUE, min_size=0)
    if image.shape != reference.shape:
        raise DermisError(f"image and reference must have the same shape, got {image.shape} and {reference.shape}")
    first = lab_from_display(tone_map(image * albedo, exposure))
    second = lab_from_display(tone_map(reference * albedo, exposure))
    return np.asarray(colour.delta_E(first, second, method="CIE 2000"), dtype=np.float64)


def compare_images(image, reference, mask, albedo=(1.0, 1.0, 1.0), exposure: float = DEFAULT_EXPOSURE) -> dict:
    """RMSE, largest absolute error and mean CIEDE2000 of ``image`` against ``reference``.

    Parameters
    ----------
    image, reference : array_like, shape (height, width, 3)
        Linear images of the same view.
    mask : array_like, shape (height, width), bool
        Pixels that count (the sphere).
    albedo, exposure
        Display settings for ``mean_de2000`` (see :func:`delta_e2000`).

    Returns
    -------
    dict
        ``rmse``, ``max_abs`` (linear units, 1 = unit irradiance) and ``mean_de2000``, as floats.
    """
    image = reals(image, "image", IMAGE_VALUE)
    reference = reals(reference, "reference", IMAGE_VALUE)
    mask = np.asarray(mask)
    if mask.dtype != bool:
        raise DermisError(f"mask must be a boolean array, got dtype {mask.dtype}")
    if image.shape != reference.shape or image.shape[:-1] != mask.shape or image.shape[-1] != 3:
        raise DermisError(
            f"images must share a shape (height, width, 3) matching the mask, got {image.shape}, "
            f"{reference.shape} and mask {mask.shape}"
        )
    if not mask.any():
        raise DermisError("the mask selects no pixels")
    a, b = image[mask], reference[mask]
    difference = a - b
    return {
        "rmse": float(np.sqrt(np.mean(difference**2))),
        "max_abs": float(np.max(np.abs(difference))),
        "mean_de2000": float(np.mean(delta_e2000(a, b, albedo=albedo, exposure=exposure))),
    }
