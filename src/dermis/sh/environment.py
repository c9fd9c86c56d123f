"""Read environment maps for projection: OpenEXR, Radiance .hdr and NumPy .npy files.

An ``.exr`` or ``.hdr`` file holds an equirect image (row 0 at the top, see
:mod:`dermis.sh.projection` for the axes); an ``.npy`` file holds either an equirect (H, W, 3) or a
cubemap (6, N, N, 3) array. Values are linear radiance; nothing is decoded from sRGB.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dermis.errors import DermisError
from dermis.io.exr import decode_exr
from dermis.io.reading import read_input_bytes
from dermis.sh.rgbe import read_hdr
from dermis.validation import describe

#: File name suffixes :func:`read_environment` understands.
ENVIRONMENT_SUFFIXES = (".exr", ".hdr", ".pic", ".npy")


def read_exr(path) -> np.ndarray:
    """Read the R, G, B (or Y) channels of an OpenEXR image as float32 (H, W, 3), row 0 at the top."""
    path = Path(path)
    data = read_input_bytes(path, "environment file")
    image, _ = decode_exr(data)
    return np.repeat(image, 3, axis=-1) if image.shape[-1] == 1 else image[..., :3]


def read_npy(path) -> np.ndarray:
    """Read an equirect (H, W, 3) or cubemap (6, N, N, 3) array from a ``.npy`` file."""
    from dermis.io.npy import load_npy

    path = Path(path)
    # Header and length are checked before anything is allocated (dermis.io.npy).
    return load_npy(read_input_bytes(path, "environment file"), f"environment file {path}")


def read_environment(path) -> np.ndarray:
    """Read an environment map from ``path`` (.exr, .hdr/.pic or .npy) as a float array.

    Returns
    -------
    ndarray, shape (H, W, 3) or (6, N, N, 3)
    """
    if not isinstance(path, (str, Path)) or not str(path):
        raise DermisError(f"an environment file is a path (.exr, .hdr or .npy), got {describe(path)}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".exr":
        return read_exr(path)
    if suffix in (".hdr", ".pic"):
        return read_hdr(path)
    if suffix == ".npy":
        return read_npy(path)
    raise DermisError(f"unsupported environment file {path.name}: use one of {', '.join(ENVIRONMENT_SUFFIXES)}")
