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
