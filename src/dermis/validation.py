"""Checks of user-given parameters shared by every module, raising :class:`DermisError`."""

from __future__ import annotations

import numpy as np

from dermis.errors import DermisError


def rgb(value, what: str) -> np.ndarray:
    """A scalar or an RGB triple as a finite float64 array of shape (3,).

    Parameters
    ----------
    value : float or array_like, shape (3,)
        One number (used for every channel) or one per channel.
    what : str
        Name of the parameter, for the error message.

    Raises
    ------
    DermisError
        If ``value`` is neither one number nor three, or is not finite.
    """
    try:
        array = np.broadcast_to(np.asarray(value, dtype=np.float64), (3,)).copy()
    except (TypeError, ValueError):
        raise DermisError(f"{what} must be one number or three (RGB), got {value!r}") from None
    if not np.all(np.isfinite(array)):
        raise DermisError(f"{what} must be finite, got {array.tolist()}")
    return array


#: Largest width or height of a baked texture, texels (every GPU API since D3D11 samples it).
CONSTANT_MAXIMUM_TEXTURE_SIZE = 8192


def texel_count(value, what: str, maximum: int = CONSTANT_MAXIMUM_TEXTURE_SIZE) -> int:
    """A texture side length: an integer in 1..``maximum`` texels.

    Raises
    ------
    DermisError
        For a non-integer (booleans included) or a count out of range.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise DermisError(f"{what} must be an integer number of texels, got {value!r}")
    if not 1 <= int(value) <= maximum:
        raise DermisError(f"{what} must be between 1 and {maximum} texels, got {value}")
    return int(value)


def positive_number(value, what: str, unit: str) -> float:
    """A finite number > 0; ``what`` and ``unit`` name it in messages.

    Raises
    ------
    DermisError
        For anything that is not a finite positive number.
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise DermisError(f"{what} must be a number ({unit}), got {value!r}") from None
    if not np.isfinite(number) or number <= 0.0:
        raise DermisError(f"{what} must be finite and > 0 ({unit}), got {value!r}")
    return number


def largest_curvature(kappa_max) -> float:
    """The curvature of a LUT's last row, kappa_max: a finite number > 0, in 1/mm."""
    return positive_number(kappa_max, "kappa_max", "1/mm")
