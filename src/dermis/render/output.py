"""Writing rendered frames: ``.exr`` holds linear radiance, ``.png`` the display frame.

EXR goes through :func:`dermis.io.write_texture` (32-bit float, with its JSON sidecar). The PNG is
the 8-bit sRGB frame exactly as the composite pass produced it, written with pypng (no sidecar: it
is a picture, not a texture), atomically.
"""

from __future__ import annotations

import io
import struct
import zlib
from pathlib import Path

import numpy as np

from dermis.errors import DermisError
from dermis.io.atomic import atomic_write_bytes

FRAME_SUFFIXES = (".exr", ".png")


def png_bytes(image: np.ndarray) -> bytes:
    """8-bit sRGB-tagged PNG bytes of an (H, W, 3) uint8 image (deterministic)."""
    import png

    image = np.ascontiguousarray(image, dtype=np.uint8)
    height, width, _ = image.shape
    writer = png.Writer(width, height, greyscale=False, bitdepth=8, compression=9)
    stream = io.BytesIO()
    writer.write(stream, image.reshape(height, width * 3))
    data = stream.getvalue()
    # Insert an sRGB chunk (rendering intent 0, perceptual) after IHDR so viewers know the encoding.
    chunk = b"sRGB" + b"\x00"
    srgb = struct.pack(">I", 1) + chunk + struct.pack(">I", zlib.crc32(chunk) & 0xFFFFFFFF)
    ihdr_end = 8 + 8 + 13 + 4
    return data[:ihdr_end] + srgb + data[ihdr_end:]


def write_frame(result, path, metadata: dict | None = None) -> Path:
    """Write a :class:`~dermis.render.RenderResult` to ``path`` (.exr linear or .png display; a
    pipe or terminal without either suffix gets the PNG).

    Raises
    ------
    DermisError
        For another suffix, an unwritable folder, or a frame with NaN or infinite pixels.
    """
    from dermis.io.atomic import is_stream

    bad = int(np.count_nonzero(~np.isfinite(np.asarray(result.linear))))
    if bad:  # a renderer fault: the 8-bit PNG would show it as an ordinary colour
        raise DermisError(
            f"the rendered frame has {bad} NaN or infinite values; nothing written (check the scene's settings)"
        )
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FRAME_SUFFIXES and is_stream(path):  # a pipe or terminal (-o /dev/stdout): the PNG
        suffix = ".png"
    if suffix == ".exr":
        from dermis.io import write_texture

        return write_texture(path, result.linear, format="exr-float", encoding="linear", metadata=metadata)
    if suffix == ".png":
        return atomic_write_bytes(path, png_bytes(result.display))
    raise DermisError(f"output must end in {' or '.join(FRAME_SUFFIXES)}, got {path.name}")
