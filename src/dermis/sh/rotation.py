"""Rotation of band-2 SH coefficients about the up axis (+Y): an environment turned in place.

Rotation maps each band onto itself, so the 9 x 9 matrix M with f(R^-1 d) = sum_i (M c)_i Y_i(d)
is found exactly (to rounding) by least squares from the basis at a set of directions that
determines band 2 (Fibonacci points here, 64 of them): Y(R^-1 d_k) = Y(d_k) M. The same holds for
any rotation; only the one about +Y is offered because that is how an environment is turned
under a scene (the horizon stays level).
"""

from __future__ import annotations

import math

import numpy as np

from dermis.sh.basis import as_coefficients, sh_basis

#: Directions the rotation is fitted at (any set that determines band 2 gives the same matrix).
CONSTANT_ROTATION_POINTS = 64


def _fibonacci_directions(count: int) -> np.ndarray:
    """``count`` unit vectors spread over the sphere (the golden-angle spiral), shape (count, 3)."""
    k = np.arange(count) + 0.5
    y = 1.0 - 2.0 * k / count
    ring = np.sqrt(1.0 - y * y)
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    return np.stack([ring * np.cos(phi), y, ring * np.sin(phi)], -1)


def sh_rotate_y(sh, degrees: float) -> np.ndarray:
    """Coefficients of the environment ``sh`` turned by ``degrees`` about +Y.

    Parameters
    ----------
    sh : array_like, shape (9,) or (9, C)
        Band-2 coefficients (dermis.sh order).
    degrees : float
        Right-handed about +Y: positive turns +Z towards +X (what was seen along +Z is then seen
        along +Z rotated by that angle towards +X).

    Returns
    -------
    ndarray, shape (9, 3)
    """
    coefficients = as_coefficients(sh)
    angle = math.radians(float(degrees))
    c, s = math.cos(angle), math.sin(angle)
    # R maps +Z to (sin, 0, cos): x' = c x + s z, z' = -s x + c z; its inverse is its transpose.
    rotation = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    directions = _fibonacci_directions(CONSTANT_ROTATION_POINTS)
    matrix, *_ = np.linalg.lstsq(sh_basis(directions), sh_basis(directions @ rotation), rcond=None)
    return matrix @ coefficients
