"""Checks of user-given parameters shared by every module, raising :class:`DermisError`.

This module is the one place that says which values dermis accepts and in which ranges; the public
functions of :mod:`dermis.profiles`, :mod:`dermis.bake`, :mod:`dermis.sh`, :mod:`dermis.reference`
and the scene loader of :mod:`dermis.render` check their arguments through it.

Policy
------
* **A real number** is a Python ``int`` or ``float``, a NumPy integer or floating scalar, or a 0-d
  NumPy array of one. Never ``bool``, ``str``, ``None`` or ``complex`` (``"0.5"`` is refused, not
  parsed), and always finite. :func:`real` checks one.
* **A count** (texels, samples, taps, an index) is a Python ``int`` or a NumPy integer, never
  ``bool`` and never a float: ``16.0`` is refused like ``"16"``, so a count is never silently
  rounded. :func:`count` checks one; a seed (:func:`seed`) is a count in 0..2**63 - 1.
* **An array of numbers** is anything :func:`numpy.asarray` turns into an integer or floating
  array (lists, tuples, arrays); boolean, complex, string and object arrays (``None`` inside,
  ragged lists) are refused, every element must be finite. :func:`reals` checks one, :func:`rgb`
  one number or an RGB triple.
* **A choice** is a ``str`` from a fixed list (:func:`choice`); **a flag** is a ``bool``.

Every message names the parameter, the accepted kind and range with its unit, and the value given
(shortened to one line), so that it says what to change.

Ranges
------
The physical ranges (:class:`Range` constants below) are where dermis's integrators have been
checked to stay accurate and meaningful: a profile's length scale between 1 um and 100 mm covers
everything from a fine pore to a marble block at the curvatures the bakers accept (up to
:data:`CURVATURE_MAX_PER_MM`); outside it the bakes are no longer what they claim to be (values
underflow to zero, kernels fall between texels), so they are refused instead of baked.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from dermis.errors import DermisError


@dataclass(frozen=True)
class Range:
    """An interval of accepted values with its unit, written as in the error messages.

    Attributes
    ----------
    low, high : float
        Ends of the interval.
    unit : str
        Unit shown after the interval ("mm", "1/mm", "" for none).
    low_open, high_open : bool
        Whether the end itself is excluded.
    """

    low: float
    high: float
    unit: str = ""
    low_open: bool = False
    high_open: bool = False

    def contains(self, value) -> np.ndarray | bool:
        """Whether ``value`` (a number or an array) lies in the interval, elementwise."""
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above & below

    def __str__(self) -> str:
        if math.isinf(self.high):
            text = f"{'>' if self.low_open else '>='} {self.low:g}"
        else:
            left = "(" if self.low_open else "["
            right = ")" if self.high_open else "]"
            text = f"{left}{self.low:g}, {self.high:g}{right}"
        return f"{text} {self.unit}" if self.unit else text


#: Largest width or height of a baked texture, texels (every GPU API since D3D11 samples it).
CONSTANT_MAXIMUM_TEXTURE_SIZE = 8192

#: Largest curvature the bakers accept, 1/mm (a radius of 10 um; skin's smallest is ~0.5 mm).
CURVATURE_MAX_PER_MM = 100.0

#: Total diffuse reflectance (surface albedo) of a profile, per channel. Below 1e-6 a channel is
#: black in every texture format; above 1 a profile creates light.
ALBEDO = Range(1e-6, 1.0)

#: Burley's shape distance d and mean free path l, mm.
LENGTH_SCALE_MM = Range(1e-3, 100.0, "mm")

#: Variance of one Gaussian of a sum, mm^2 (standard deviations 1 um to 100 mm).
GAUSSIAN_VARIANCE_MM2 = Range(1e-6, 1e4, "mm^2")

#: Dipole absorption and reduced scattering coefficients, 1/mm (mean free paths 1 um to 1 m).
DIPOLE_COEFFICIENT_PER_MM = Range(1e-3, 1e3, "1/mm")

#: Relative index of refraction (medium over outside): skin is about 1.4; the F_dr fit of the
#: dipole holds for 1 <= eta <= 2.
ETA = Range(1.0, 2.0)

#: Radii of a tabulated profile, mm, and the smallest spacing between two of them.
TABLE_RADIUS_MM = Range(0.0, 1000.0, "mm")
TABLE_SPACING_MIN_MM = 1e-6

#: Largest curvature at a LUT's last row, 1/mm.
KAPPA_MAX = Range(0.0, CURVATURE_MAX_PER_MM, "1/mm", low_open=True)

#: A curvature at which a LUT or a model is evaluated, 1/mm.
CURVATURE = Range(0.0, CURVATURE_MAX_PER_MM, "1/mm")

#: Radius of a sphere (reference images, emitters, meshes), mm.
RADIUS_MM = Range(1e-3, 1e4, "mm")

#: Coordinates of positions (camera, lights, objects, probes), mm.
COORDINATE_MM = Range(-1e6, 1e6, "mm")

#: A non-negative light quantity (intensity, radiance, irradiance, colour channel), linear: finite,
#: with room below float32's largest value for sums and exposure.
LIGHT = Range(0.0, 1e12)

#: Radiance of an environment map texel, linear (negative values come from SH ringing).
RADIANCE = Range(-1e30, 1e30)

#: An albedo (reflectance of a surface), per channel.
REFLECTANCE = Range(0.0, 1.0)

#: Exposure, EV (a factor of 2**EV): +-30 EV spans any scene float32 can hold.
EXPOSURE_EV = Range(-30.0, 30.0, "EV")

#: Vertical field of view of a camera, degrees.
FOV_DEG = Range(0.1, 170.0, "degrees")

#: Near and far clip distances, mm, and their largest ratio (a 24-bit depth buffer).
CLIP_MM = Range(1e-3, 1e7, "mm")
CLIP_RATIO_MAX = 1e6

#: Largest number of draws of a random sample and the largest seed.
SAMPLES_MAX = 10**8
SEED_MAX = 2**63 - 1


def describe(value, limit: int = 60) -> str:
    """``repr(value)`` on one line, shortened to about ``limit`` characters, for messages."""
    if isinstance(value, np.ndarray) and value.size > 8:
        text = f"an array of shape {value.shape} and dtype {value.dtype}"
    else:
        try:
            text = repr(value)
        except Exception:  # a user object whose repr fails still gets a message
            text = f"a {type(value).__name__}"
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _kind(bounds: Range | None) -> str:
    return f"a finite number in {bounds}" if bounds is not None else "a finite number"


def is_real_scalar(value) -> bool:
    """Whether ``value`` is a real number by the policy (see the module notes), finite or not."""
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, np.ndarray):
        return value.ndim == 0 and value.dtype.kind in "iuf"
    return isinstance(value, (numbers.Integral, float, np.floating)) and not isinstance(value, complex)


def real(value, what: str, bounds: Range | None = None) -> float:
    """A real number (see the module notes) as a float, checked against ``bounds``.

    Parameters
    ----------
    value : int, float or NumPy real scalar
        What the user gave.
    what : str
        Name of the parameter, for the message.
    bounds : Range, optional
        Accepted interval; any finite number if omitted.

    Raises
    ------
    DermisError
        For a bool, str, None, complex, NaN, infinity or a value outside ``bounds``.
    """
    if not is_real_scalar(value):
        raise DermisError(f"{what} must be {_kind(bounds)}, got {describe(value)}")
    number = float(value)
    if not math.isfinite(number) or (bounds is not None and not bounds.contains(number)):
        raise DermisError(f"{what} must be {_kind(bounds)}, got {describe(value)}")
    return number


def count(value, what: str, low: int, high: int, unit: str = "") -> int:
    """A count (see the module notes) in ``low``..``high``.

    Raises
    ------
    DermisError
        For a bool, a float (even an integral one), a str, None or a count out of range.
    """
    suffix = f" {unit}" if unit else ""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer)):
        raise DermisError(f"{what} must be an integer in {low}..{high}{suffix}, got {describe(value)}")
    if not low <= int(value) <= high:
        raise DermisError(f"{what} must be an integer in {low}..{high}{suffix}, got {int(value)}")
    return int(value)


def seed(value, what: str = "seed") -> int:
    """A random seed: an integer in 0..2**63 - 1."""
    return count(value, what, 0, SEED_MAX)


def choice(value, what: str, options) -> str:
    """One of ``options`` (strings), compared exactly."""
    options = tuple(options)
    if not isinstance(value, str) or value not in options:
        raise DermisError(f"{what} must be one of {', '.join(map(str, options))}, got {describe(value)}")
    return value


def flag(value, what: str) -> bool:
    """A ``bool`` (``True`` or ``False``); numbers and strings are refused."""
    if not isinstance(value, (bool, np.bool_)):
        raise DermisError(f"{what} must be true or false, got {describe(value)}")
    return bool(value)


def reals(value, what: str, bounds: Range | None = None, *, shape=None, ndim=None, min_size: int = 1) -> np.ndarray:
    """An array of numbers (see the module notes) as float64, every element checked.

    Parameters
    ----------
    value : array_like
        What the user gave.
    what : str
        Name of the parameter, for the message.
    bounds : Range, optional
        Accepted interval of every element.
    shape : tuple, optional
        Required shape; ``-1`` in it matches any length.
    ndim : int, optional
        Required number of dimensions.
    min_size : int
        Fewest elements accepted (1 by default: an empty array is refused).

    Raises
    ------
    DermisError
        For a non-numeric, complex, boolean or ragged input, a wrong shape, a NaN or infinity, or
        an element outside ``bounds``.
    """
    if value is None or isinstance(value, (str, bytes)):
        raise DermisError(f"{what} must be an array of numbers, got {describe(value)}")
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        raise DermisError(f"{what} must be an array of numbers, got {describe(value)}") from None
    if array.dtype.kind not in "iuf":
        raise DermisError(f"{what} must be real numbers (not {array.dtype.name} values), got {describe(value)}")
    array = array.astype(np.float64, copy=False)
    if ndim is not None and array.ndim != ndim:
        raise DermisError(f"{what} must have {ndim} dimension(s), got shape {array.shape}")
    if shape is not None and (
        array.ndim != len(shape) or any(want not in (-1, got) for want, got in zip(shape, array.shape, strict=True))
    ):
        wanted = "(" + ", ".join("n" if want == -1 else str(want) for want in shape) + ")"
        raise DermisError(f"{what} must have shape {wanted}, got {array.shape}")
    if array.size < min_size:
        raise DermisError(f"{what} needs at least {min_size} value(s), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise DermisError(f"{what} must be finite (no NaN or infinity)")
    if bounds is not None and not np.all(bounds.contains(array)):
        outside = array[~bounds.contains(array)].reshape(-1)[0]
        raise DermisError(f"{what} must lie in {bounds}, got {float(outside):g}")
    return array


def rgb(value, what: str, bounds: Range | None = None) -> np.ndarray:
    """A scalar or an RGB triple as a finite float64 array of shape (3,).

    Parameters
    ----------
    value : float or array_like, shape (3,)
        One number (used for every channel) or one per channel.
    what : str
        Name of the parameter, for the error message.
    bounds : Range, optional
        Accepted interval of every channel.

    Raises
    ------
    DermisError
        If ``value`` is neither one number nor three real numbers, is not finite or is outside
        ``bounds``.
    """
    array = reals(value, what, bounds)
    if array.shape not in ((), (1,), (3,)):
        raise DermisError(f"{what} must be one number or three (RGB), got shape {array.shape}")
    return np.broadcast_to(array.reshape(-1), (3,)).copy()


def direction(value, what: str) -> np.ndarray:
    """A non-zero vector of three real numbers, returned normalised, float64 shape (3,)."""
    array = reals(value, what, shape=(3,))
    length = float(np.linalg.norm(array))
    if not math.isfinite(length) or length < 1e-12:
        raise DermisError(f"{what} must be a non-zero vector of three numbers, got {array.tolist()}")
    return array / length


def path(value, what: str):
    """A file path: a non-empty ``str`` or ``os.PathLike`` without NUL characters, as a Path."""
    import os
    from pathlib import Path

    if not isinstance(value, (str, os.PathLike)) or not str(os.fspath(value)) or "\0" in str(os.fspath(value)):
        raise DermisError(f"{what} must be a file path (a non-empty str or Path), got {describe(value)}")
    return Path(value)


def texel_count(value, what: str, maximum: int = CONSTANT_MAXIMUM_TEXTURE_SIZE) -> int:
    """A texture side length: an integer in 1..``maximum`` texels.

    Raises
    ------
    DermisError
        For a non-integer (booleans and floats included) or a count out of range.
    """
    return count(value, what, 1, maximum, "texels")


def largest_curvature(kappa_max) -> float:
    """The curvature of a LUT's last row, kappa_max, in :data:`KAPPA_MAX` (0, 100] 1/mm."""
    return real(kappa_max, "kappa_max", KAPPA_MAX)


#: Total reflectance per channel of a profile given as a sum or a table: :data:`ALBEDO`, with room
#: for a fitted sum of Gaussians, which may overshoot an albedo-1 profile by a few percent beyond the
#: fitted range.
TOTAL_REFLECTANCE = Range(ALBEDO.low, 1.05)


def total_reflectance(total: np.ndarray, what: str) -> np.ndarray:
    """Check a profile's total reflectance per channel against :data:`TOTAL_REFLECTANCE`."""
    if not np.all(np.isfinite(total)) or not np.all(TOTAL_REFLECTANCE.contains(total)):
        raise DermisError(
            f"{what}: the total reflectance per channel must lie in {TOTAL_REFLECTANCE}, "
            f"got {np.round(total, 8).tolist()}"
        )
    return total
