"""Reader for Radiance RGBE (``.hdr``, ``.pic``) images, written from the format description.

A file is a text header (``#?RADIANCE`` or ``#?RGBE``, then ``NAME=value`` lines, among them
``FORMAT=32-bit_rle_rgbe``), a blank line, a resolution line (``-Y H +X W``: H scanlines from the
top, each W pixels from left to right) and the scanlines. A scanline is either flat (4 bytes per
pixel: R, G, B mantissas and a shared exponent), or "new" run-length encoded: the bytes 2, 2, W >> 8,
W & 255, then each of the four components in turn as packets, a count byte n > 128 followed by one
byte repeated n - 128 times, or n <= 128 followed by n literal bytes. A pixel decodes as
(m + 0.5) 2^(e - 136) per channel, and as 0 where e = 0 (Ward 1991). ``EXPOSURE=`` values multiply
into the pixels when the file was written, so they are divided out here to return the original
radiance.

The old run-length scheme (pixels (1, 1, 1, n) repeating the previous pixel) predates 1991 and is
rejected with a clear error, as are XYZE files and rotated or flipped resolution lines other than
``-Y H +X W`` and ``+Y H +X W``.

References
----------
.. [1] Ward, G. (1991). Real pixels. Graphics Gems II, pp. 80-83 (the RGBE encoding).
.. [2] Ward, G. (1994-). Radiance file formats, "Picture file format (.hdr, .pic)" section of the
   Radiance reference manual (header, resolution string, run-length scanlines).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dermis.errors import DermisError
from dermis.io.reading import check_image_size, read_input_bytes

_MAGIC = (b"#?RADIANCE", b"#?RGBE")


def _parse_header(data: bytes, path) -> tuple[int, int, bool, float, int]:
    """Return (height, width, flip_rows, exposure, offset of the first scanline)."""
    if not data.startswith(_MAGIC):
        raise DermisError(f"{path} is not a Radiance .hdr file (it does not start with #?RADIANCE)")
    end = data.find(b"\n\n")
    if end < 0:
        raise DermisError(f"{path}: the Radiance header has no blank line before the image")
    exposure = 1.0
    for line in data[:end].split(b"\n")[1:]:
        if line.startswith(b"FORMAT="):
            fmt = line[len(b"FORMAT=") :].strip()
            if fmt != b"32-bit_rle_rgbe":
                raise DermisError(f"{path}: pixel format {fmt.decode(errors='replace')} is not supported; save as RGBE")
        elif line.startswith(b"EXPOSURE="):
            try:
                exposure *= float(line[len(b"EXPOSURE=") :])
            except ValueError:
                raise DermisError(f"{path}: malformed EXPOSURE line in the header") from None
    newline = data.find(b"\n", end + 2)
    if newline < 0:
        raise DermisError(f"{path}: the resolution line is missing")
    fields = data[end + 2 : newline].split()
    if len(fields) != 4 or fields[0] not in (b"-Y", b"+Y") or fields[2] != b"+X":
        raise DermisError(f"{path}: only '-Y H +X W' (or '+Y H +X W') images are supported")
    try:
        height, width = int(fields[1]), int(fields[3])
    except ValueError:
        raise DermisError(f"{path}: malformed resolution line") from None
    if height <= 0 or width <= 0 or not (exposure > 0.0):
        raise DermisError(f"{path}: image size and EXPOSURE must be positive")
    check_image_size(height, width, str(path), texel_bytes=_fewest_bytes(width) / width, available=len(data) - newline)
    return height, width, fields[0] == b"+Y", exposure, newline + 1


def _fewest_bytes(width: int) -> int:
    """Fewest bytes a scanline of ``width`` pixels can take: 4 per pixel flat, or run-length
    encoded, a 4-byte start and per component one 2-byte run per 127 pixels."""
    if 8 <= width < 32768:
        return min(4 * width, 4 + 4 * 2 * -(-width // 127))
    return 4 * width


def _decode_scanline(data: bytes, offset: int, width: int, path) -> tuple[np.ndarray, int]:
    """Decode one scanline starting at ``offset``; returns ((width, 4) uint8, next offset)."""
    head = data[offset : offset + 4]
    if len(head) < 4:
        raise DermisError(f"{path}: the file ends inside the image data")
    if 8 <= width < 32768 and head[0] == 2 and head[1] == 2 and head[2] < 128:
        if (head[2] << 8) | head[3] != width:
            raise DermisError(f"{path}: a run-length scanline has the wrong width")
        offset += 4
        line = np.empty((4, width), dtype=np.uint8)
        for component in range(4):
            target = line[component]
            x = 0
            while x < width:
                if offset >= len(data):
                    raise DermisError(f"{path}: the file ends inside the image data")
                count = data[offset]
                offset += 1
                if count > 128:
                    count -= 128
                    if x + count > width:
                        raise DermisError(f"{path}: a run overflows its scanline")
                    if offset >= len(data):
                        raise DermisError(f"{path}: the file ends inside the image data")
                    target[x : x + count] = data[offset]
                    offset += 1
                else:
                    if count == 0 or x + count > width:
                        raise DermisError(f"{path}: a literal packet overflows its scanline")
                    if offset + count > len(data):
                        raise DermisError(f"{path}: the file ends inside the image data")
                    target[x : x + count] = np.frombuffer(data, np.uint8, count, offset)
                    offset += count
                x += count
        return line.T, offset
    flat = np.frombuffer(data, np.uint8, min(4 * width, len(data) - offset), offset)
    if flat.size < 4 * width:
        raise DermisError(f"{path}: the file ends inside the image data")
    pixels = flat.reshape(width, 4)
    if np.any((pixels[:, 0] == 1) & (pixels[:, 1] == 1) & (pixels[:, 2] == 1)):
        raise DermisError(f"{path}: old-style (pre-1991) run-length encoding is not supported")
    return pixels, offset + 4 * width


def rgbe_to_float(rgbe) -> np.ndarray:
    """Decode RGBE bytes (..., 4) to linear float32 (..., 3): (m + 0.5) 2^(e - 136), 0 where e = 0."""
    rgbe = np.asarray(rgbe, dtype=np.uint8)
    exponent = rgbe[..., 3:4].astype(np.int32)
    scale = np.ldexp(1.0, exponent - 136)
    value = (rgbe[..., :3].astype(np.float64) + 0.5) * scale
    return np.where(exponent == 0, 0.0, value).astype(np.float32)


def read_hdr(path) -> np.ndarray:
    """Read a Radiance ``.hdr`` image as linear float32 (H, W, 3), row 0 at the top.

    Raises
    ------
    DermisError
        If the file is missing, truncated, or uses a variant this reader does not support.
    """
    path = Path(path)
    data = read_input_bytes(path, "environment file")
    height, width, flip_rows, exposure, offset = _parse_header(data, path)
    rows = np.empty((height, width, 4), dtype=np.uint8)
    for row in range(height):
        rows[row], offset = _decode_scanline(data, offset, width, path)
    image = rgbe_to_float(rows)
    if flip_rows:
        image = image[::-1]
    if exposure != 1.0:
        image = (image / np.float32(exposure)).astype(np.float32)
    return np.ascontiguousarray(image)
