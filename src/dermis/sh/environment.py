"""Read environment maps for projection: OpenEXR, Radiance .hdr and NumPy .npy files.

An ``.exr`` or ``.hdr`` file holds an equirect image (row 0 at the top, see
:mod:`dermis.sh.projection` for the axes); an ``.npy`` file holds either an equirect (H, W, 3) or a
cubemap (6, N, N, 3) array. Values are linear radiance; nothing is decoded from sRGB.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dermis.errors import DermisError
from dermis.sh.rgbe import read_hdr

#: File name suffixes :func:`read_environment` understands.
ENVIRONMENT_SUFFIXES = (".exr", ".hdr", ".pic", ".npy")


def read_exr(path) -> np.ndarray:
    """Read the R, G, B (or Y) channels of an OpenEXR image as float32 (H, W, 3), row 0 at the top."""
    import OpenEXR

    path = Path(path)
    if not path.is_file():
        raise DermisError(f"environment file not found: {path}")
    try:
        with OpenEXR.File(str(path), separate_channels=True) as exr:
            channels = {name: channel.pixels for name, channel in exr.channels().items()}
    except Exception as error:  # OpenEXR raises plain exceptions for unreadable files
        raise DermisError(f"cannot read OpenEXR file {path}: {error}") from None
    if all(name in channels for name in "RGB"):
        planes = [channels[name] for name in "RGB"]
    elif "Y" in channels:
        planes = [channels["Y"]] * 3
    else:
        raise DermisError(f"{path} has no R, G, B (or Y) channels; found {', '.join(sorted(channels))}")
    return np.stack([np.asarray(plane, dtype=np.float32) for plane in planes], axis=-1)


def read_npy(path) -> np.ndarray:
    """Read an equirect (H, W, 3) or cubemap (6, N, N, 3) array from a ``.npy`` file."""
    path = Path(path)
    try:
        array = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise DermisError(f"environment file not found: {path}") from None
    except (OSError, ValueError) as error:
        raise DermisError(f"cannot read {path} as a NumPy array: {error}") from None
    if not np.issubdtype(array.dtype, np.number):
        raise DermisError(f"{path} must hold a numeric array, got dtype {array.dtype}")
    return array


def read_environment(path) -> np.ndarray:
    """Read an environment map from ``path`` (.exr, .hdr/.pic or .npy) as a float array.

    Returns
    -------
    ndarray, shape (H, W, 3) or (6, N, N, 3)
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".exr":
        return read_exr(path)
    if suffix in (".hdr", ".pic"):
        return read_hdr(path)
    if suffix == ".npy":
        return read_npy(path)
    raise DermisError(f"unsupported environment file {path.name}: use one of {', '.join(ENVIRONMENT_SUFFIXES)}")
