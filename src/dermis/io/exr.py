"""OpenEXR files (half or float pixels) through the ``OpenEXR`` package's ``File`` API (>= 3.2).

Channels are named R, G, B, A for 3 and 4 channels and Y for one (the OpenEXR convention for a
single luminance-like channel). The file is a single-part scanline image with ZIP compression
(lossless; one 16-row block per chunk), increasing-y line order, so row 0 of the array is the top
row of the image, and a ``chromaticities`` attribute with the BT.709 primaries and D65 white
(dermis colours are linear Rec.709). Bytes are built in memory: the writer embeds no time stamp, so the same array
gives the same bytes.

References
----------
Kainz, Bogart, Stanczyk, Hillman (2013), "Technical Introduction to OpenEXR", Industrial Light &
Magic (channel naming, half/float pixel types, line order, the chromaticities attribute).
ITU-R Recommendation BT.709-6 (2015), "Parameter values for the HDTV standards for production and
international programme exchange", items 1.3 (primaries) and 1.4 (white point D65).
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import os
import struct
import sys
import tempfile

import numpy as np
import OpenEXR

from dermis.errors import DermisError
from dermis.io.reading import check_image_size

#: Pixel types this module writes, by name, with the NumPy dtype OpenEXR expects for each.
PIXEL_TYPES = {"half": np.float16, "float": np.float32}

_CHANNEL_NAMES = {1: ("Y",), 3: ("R", "G", "B"), 4: ("R", "G", "B", "A")}

#: CIE xy of the red, green, blue primaries and the D65 white point of ITU-R BT.709 (also sRGB's),
#: in the order of the OpenEXR ``chromaticities`` attribute: the space dermis colours live in.
DATA_BT709_CHROMATICITIES = (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290)


def channel_names(channels: int) -> tuple[str, ...]:
    """OpenEXR channel names used for an image with ``channels`` channels (1, 3 or 4)."""
    return _CHANNEL_NAMES[channels]


def encode_exr(image: np.ndarray, pixel_type: str) -> bytes:
    """OpenEXR file bytes of ``image``.

    Parameters
    ----------
    image : ndarray, shape (H, W, C), float32
        C in (1, 3, 4); finite, and within the half range when ``pixel_type`` is ``"half"``.
    pixel_type : {"half", "float"}

    Returns
    -------
    bytes
    """
    dtype = PIXEL_TYPES[pixel_type]
    names = channel_names(image.shape[2])
    channels = {name: np.ascontiguousarray(image[:, :, index].astype(dtype)) for index, name in enumerate(names)}
    header = {
        "compression": OpenEXR.ZIP_COMPRESSION,
        "type": OpenEXR.scanlineimage,
        "lineOrder": OpenEXR.INCREASING_Y,
        "chromaticities": DATA_BT709_CHROMATICITIES,
    }
    stream = io.BytesIO()
    with OpenEXR.File(header, channels) as exr_file:
        exr_file.write(stream)
    return stream.getvalue()


#: The four bytes every OpenEXR file starts with (20000630 as a little-endian int32).
MAGIC = b"\x76\x2f\x31\x01"


def _attributes(data: bytes):
    """(name, type, value bytes) of each attribute of the first header, bounds-checked."""
    offset = 8
    while True:
        end = data.find(b"\0", offset, offset + 256)
        if end < 0:
            raise DermisError("not a readable OpenEXR file: the header is truncated")
        if end == offset:
            return
        name = data[offset:end]
        type_end = data.find(b"\0", end + 1, end + 257)
        if type_end < 0 or type_end + 5 > len(data):
            raise DermisError("not a readable OpenEXR file: the header is truncated")
        (size,) = struct.unpack_from("<i", data, type_end + 1)
        start = type_end + 5
        if size < 0 or start + size > len(data):
            raise DermisError("not a readable OpenEXR file: an attribute runs past the end of the file")
        yield name, data[end + 1 : type_end], data[start : start + size]
        offset = start + size


def check_exr_header(data: bytes) -> tuple[int, int]:
    """Check an OpenEXR file's magic number and declared size before the library reads it.

    Returns
    -------
    (height, width) : tuple of int
        Of the data window.

    Raises
    ------
    DermisError
        If the bytes are not OpenEXR, the header is truncated or has no data window, or the
        declared image exceeds :data:`dermis.io.reading.MAX_IMAGE_TEXELS` or needs a longer
        chunk offset table than the file holds.
    """
    if len(data) < 8 or data[:4] != MAGIC:
        raise DermisError("not an OpenEXR file (it does not start with the OpenEXR magic number)")
    window = None
    for name, kind, value in _attributes(data):
        if name == b"dataWindow" and kind == b"box2i" and len(value) == 16:
            window = struct.unpack("<4i", value)
    if window is None:
        raise DermisError("not a readable OpenEXR file: the header has no dataWindow")
    x_min, y_min, x_max, y_max = window
    height, width = y_max - y_min + 1, x_max - x_min + 1
    # Each block of at most 256 scanlines (the most any compression packs) has an 8-byte offset.
    check_image_size(height, width, "OpenEXR file", texel_bytes=8 / (256 * max(width, 1)), available=len(data))
    return height, width


def _flush_c_streams() -> None:
    with contextlib.suppress(OSError, AttributeError, TypeError):
        ctypes.CDLL(None).fflush(None)


@contextlib.contextmanager
def _captured_output():
    """Collect what C code writes to file descriptors 1 and 2 during the block.

    The OpenEXR library reports a damaged file on stderr and its Python binding adds a warning on
    stdout; dermis reports the problem in its own one-line error instead. Yields a function that
    returns the captured lines. The descriptors are process-wide: other threads' output during the
    call lands in the capture too.
    """
    captured: list[str] = []
    sys.stdout.flush()
    sys.stderr.flush()
    with contextlib.ExitStack() as stack:
        for descriptor in (1, 2):
            try:
                saved = os.dup(descriptor)
            except OSError:  # not open: nothing to protect
                continue
            sink = stack.enter_context(tempfile.TemporaryFile())
            os.dup2(sink.fileno(), descriptor)
            stack.callback(_restore, descriptor, saved, sink, captured)
        # The binding prints its warnings through Python's sys.stdout, which may not be fd 1.
        printed = io.StringIO()
        stack.enter_context(contextlib.redirect_stdout(printed))
        stack.enter_context(contextlib.redirect_stderr(printed))
        stack.callback(lambda: captured.extend(printed.getvalue().splitlines()))
        yield lambda: captured


def _restore(descriptor: int, saved: int, sink, captured: list[str]) -> None:
    # Python's and C's stdio buffer what the library printed: empty them into the sink first.
    sys.stdout.flush()
    sys.stderr.flush()
    _flush_c_streams()
    os.dup2(saved, descriptor)
    os.close(saved)
    sink.seek(0)
    captured.extend(sink.read(4096).decode("utf-8", "replace").splitlines())


def decode_exr(data: bytes) -> tuple[np.ndarray, dict]:
    """Pixels of an OpenEXR file as float32, and what the file says about them.

    Parameters
    ----------
    data : bytes
        A single-part scanline or tiled OpenEXR file with channels Y, or R G B, or R G B A.

    Returns
    -------
    image : ndarray, shape (H, W, C), float32
    info : dict
        ``{"pixel_type": "half" | "float", "channels": [names]}``.

    Raises
    ------
    DermisError
        If the file is not OpenEXR or its channels are not one of the sets above.
    """
    check_exr_header(data)
    with _captured_output() as messages:
        try:
            with OpenEXR.File(io.BytesIO(data), separate_channels=True) as exr_file:
                planes = {name: channel.pixels.copy() for name, channel in exr_file.channels().items()}
            failure = None
        except Exception as error:  # the binding raises plain RuntimeError/OSError for bad files
            failure = str(error)
    if failure is not None:
        said = [line.removeprefix("<python_buffer>: ") for line in messages() if line.strip()]
        said.sort(key=lambda line: "EXR_ERR" not in line)  # the library's own diagnosis first
        raise DermisError(f"not a readable OpenEXR file: {said[0] if said else failure}")
    for names in (_CHANNEL_NAMES[4], _CHANNEL_NAMES[3], _CHANNEL_NAMES[1]):
        if set(names) == set(planes):
            break
    else:
        raise DermisError(f"OpenEXR channels {sorted(planes)} are not Y, RGB or RGBA; dermis reads only those")
    dtypes = {planes[name].dtype for name in names}
    pixel_type = "half" if dtypes == {np.dtype(np.float16)} else "float"
    image = np.stack([planes[name].astype(np.float32) for name in names], axis=-1)
    return image, {"pixel_type": pixel_type, "channels": list(names)}
