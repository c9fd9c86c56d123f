"""NumPy ``.npy`` files: the array as float32, shape (H, W, C), in NumPy's own format (version 1.0).

The simplest lossless exchange with other Python tools; the header holds dtype and shape and no
time stamp, so the bytes depend only on the values.

References
----------
NumPy Enhancement Proposal 1 (NEP 1), "A simple file format for NumPy arrays" (2007).
"""

from __future__ import annotations

import io

import numpy as np

from dermis.errors import DermisError


def encode_npy(image: np.ndarray) -> bytes:
    """``.npy`` bytes of ``image`` (ndarray, shape (H, W, C)) stored as little-endian float32."""
    stream = io.BytesIO()
    np.save(stream, np.ascontiguousarray(image, dtype="<f4"), allow_pickle=False)
    return stream.getvalue()


def decode_npy(data: bytes) -> tuple[np.ndarray, dict]:
    """The array of a ``.npy`` file as float32, shape (H, W, C), and ``{"dtype": str}``.

    Raises
    ------
    DermisError
        If the bytes are not a ``.npy`` file of a numeric array with 3 dimensions.
    """
    try:
        array = np.load(io.BytesIO(data), allow_pickle=False)
    except (ValueError, OSError, EOFError) as error:
        raise DermisError(f"not a readable .npy file: {error}") from None
    if array.ndim != 3 or array.dtype.kind not in "fiu":
        raise DermisError(
            f".npy array has shape {array.shape} and dtype {array.dtype}; dermis textures are numeric (H, W, C)"
        )
    return array.astype(np.float32), {"dtype": str(array.dtype)}
