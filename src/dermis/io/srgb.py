"""The sRGB transfer function of IEC 61966-2-1:1999, section 5.2 (the piecewise curve).

dermis keeps colour linear everywhere inside and applies this curve only when a caller asks for an
sRGB-encoded PNG. The two thresholds are the published ones, 0.0031308 (linear side) and 0.04045
(encoded side); they are the rounded images of each other under the two pieces, so encode followed
by decode is the identity to within float rounding.

References
----------
IEC 61966-2-1:1999, "Multimedia systems and equipment - Colour measurement and management -
Part 2-1: Colour management - Default RGB colour space - sRGB": the non-linear transfer between
linear R, G, B and R'G'B' (a straight segment of slope 12.92 joined to
1.055 x^(1/2.4) - 0.055).
"""

from __future__ import annotations

import numpy as np

#: Linear value below which the curve is the straight line 12.92 L (IEC 61966-2-1, eq. 5).
CONSTANT_SRGB_LINEAR_THRESHOLD = 0.0031308
#: Encoded value below which the inverse curve is the straight line V / 12.92 (IEC 61966-2-1).
CONSTANT_SRGB_ENCODED_THRESHOLD = 0.04045


def srgb_encode(linear) -> np.ndarray:
    """Linear [0, 1] values to sRGB-encoded [0, 1] values (IEC 61966-2-1 piecewise curve).

    Parameters
    ----------
    linear : array_like, shape (...)
        Linear values; the curve is defined on [0, 1].

    Returns
    -------
    ndarray, shape (...), float64
        ``12.92 L`` for ``L <= 0.0031308``, else ``1.055 L^(1/2.4) - 0.055``.
    """
    linear = np.asarray(linear, dtype=np.float64)
    curve = 1.055 * np.power(np.maximum(linear, CONSTANT_SRGB_LINEAR_THRESHOLD), 1.0 / 2.4) - 0.055
    return np.where(linear <= CONSTANT_SRGB_LINEAR_THRESHOLD, 12.92 * linear, curve)


def srgb_decode(encoded) -> np.ndarray:
    """sRGB-encoded [0, 1] values back to linear values (inverse of :func:`srgb_encode`).

    Parameters
    ----------
    encoded : array_like, shape (...)
        Encoded values in [0, 1].

    Returns
    -------
    ndarray, shape (...), float64
        ``V / 12.92`` for ``V <= 0.04045``, else ``((V + 0.055) / 1.055)^2.4``.
    """
    encoded = np.asarray(encoded, dtype=np.float64)
    curve = np.power((np.maximum(encoded, CONSTANT_SRGB_ENCODED_THRESHOLD) + 0.055) / 1.055, 2.4)
    return np.where(encoded <= CONSTANT_SRGB_ENCODED_THRESHOLD, encoded / 12.92, curve)
