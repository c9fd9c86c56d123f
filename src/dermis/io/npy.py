"""NumPy ``.npy`` files: the array as float32, shape (H, W, C), in NumPy's own format (version 1.0).

The simplest lossless exchange with other Python tools; the header holds dtype and shape and no
time stamp, so the bytes depend only on the values.

References
----------
NumPy Enhancement Proposal 1 (NEP 1), "A simple file format for NumPy arrays" (2007).
"""

from __future__ import annotations

import io
import math

import numpy as np

from dermis.errors import DermisError


def encode_npy(image: np.ndarray) -> bytes:
    """``.npy`` bytes of ``image`` (ndarray, shape (H, W, C)) stored as little-endian float32."""
    stream = io.BytesIO()
    np.save(stream, np.ascontiguousarray(image, dtype="<f4"), allow_pickle=False)
    return stream.getvalue()


def load_npy(data: bytes, source: str = ".npy file") -> np.ndarray:
    """The array in ``.npy`` bytes, after checking that the header matches the file.

    The header's shape and dtype are read first; the array must be numeric (no objects, no
    pickles) and the file must hold exactly the bytes the header declares, so that a short file or
    a header declaring an enormous array is refused before anything is allocated.

    Parameters
    ----------
    data : bytes
    source : str
        What the file is, for messages.

    Returns
    -------
    ndarray
        Any numeric shape, as stored.

    Raises
    ------
    DermisError
        If the bytes are empty, not a ``.npy`` 1.0 or 2.0 file, not numeric, or their length does
        not match the header.
    """
    if not data:
        raise DermisError(f"{source} is empty; it is not a .npy file")
    stream = io.BytesIO(data)
    try:
        version = np.lib.format.read_magic(stream)
        if version == (1, 0):
            shape, fortran_order, dtype = np.lib.format.read_array_header_1_0(stream)
        elif version == (2, 0):
            shape, fortran_order, dtype = np.lib.format.read_array_header_2_0(stream)
        else:
            raise DermisError(f"{source}: .npy version {version[0]}.{version[1]} is not read; save with numpy.save")
    except (ValueError, EOFError) as error:
        raise DermisError(f"{source} is not a readable .npy file: {error}") from None
    if dtype.hasobject or dtype.kind not in "biuf":
        raise DermisError(f"{source} holds dtype {dtype}; dermis reads arrays of real numbers")
    count = math.prod(shape)
    declared = count * dtype.itemsize
    held = len(data) - stream.tell()
    if declared != held:
        raise DermisError(
            f"{source}: the header declares shape {shape} ({declared} bytes) but the file holds {held} bytes "
            "of data; it is truncated or malformed"
        )
    array = np.frombuffer(data, dtype=dtype, count=count, offset=stream.tell())
    return array.reshape(shape, order="F" if fortran_order else "C")


def decode_npy(data: bytes) -> tuple[np.ndarray, dict]:
    """The array of a ``.npy`` file as float32, shape (H, W, C), and ``{"dtype": str}``.

    Raises
    ------
    DermisError
        If the bytes are not a ``.npy`` file of a numeric array with 3 dimensions (see
        :func:`load_npy`).
    """
    array = load_npy(data)
    if array.ndim != 3 or array.dtype.kind not in "fiu":
        raise DermisError(
            f".npy array has shape {array.shape} and dtype {array.dtype}; dermis textures are numeric (H, W, C)"
        )
    return array.astype(np.float32), {"dtype": str(array.dtype)}
