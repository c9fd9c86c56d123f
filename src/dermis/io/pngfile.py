"""PNG files, 16-bit or 8-bit, linear or sRGB-encoded, through pypng (Pillow cannot write 16-bit RGB).

Values must lie in [0, 1]; they are quantised as ``round(v * (2^bits - 1))`` (round half to even),
so a linear 16-bit PNG is exact to 0.5 / 65535. Greyscale, RGB and RGBA images are written for 1, 3
and 4 channels.

Every file says its own encoding, so that the pixels never travel without it:

* linear: a gAMA chunk of 100000 (file gamma 1.0: samples are proportional to intensity);
* sRGB: an sRGB chunk (rendering intent 0, perceptual) with the gAMA 45455 that the PNG
  specification recommends writing beside it for decoders that do not know sRGB.

RGB and RGBA files also carry a cHRM chunk with the BT.709 primaries and D65 white (the primaries
of dermis's linear colours and of sRGB). Alpha is never encoded: PNG defines the alpha sample as
linear coverage in every colour space, so with ``encoding="srgb"`` only R, G, B (or Y) pass through
the sRGB curve.

Reading decides the encoding from the file itself: an sRGB chunk, or gAMA 45455, means sRGB; gAMA
100000 means linear. A PNG with neither is taken as whatever its dermis sidecar says, or else as
sRGB, the space that viewers and browsers assume for an untagged PNG.

References
----------
W3C (2003), "Portable Network Graphics (PNG) Specification (Second Edition)", sections 6.2
(alpha representation: alpha is linear), 11.3.3.1 (cHRM), 11.3.3.2 (gAMA) and 11.3.3.5 (sRGB,
which recommends gAMA 45455 and the sRGB cHRM values beside it); IEC 61966-2-1:1999 for the sRGB curve itself.
"""

from __future__ import annotations

import io
import struct

import numpy as np
import png

from dermis.errors import DermisError
from dermis.io.reading import check_image_size
from dermis.io.srgb import srgb_decode, srgb_encode

#: The eight bytes every PNG file starts with.
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

#: gAMA chunk values (file gamma times 100000) that dermis writes and recognises.
GAMA_LINEAR = 100000
GAMA_SRGB = 45455

#: cHRM chunk of BT.709 / sRGB (white x, y, red x, y, green x, y, blue x, y, times 100000), the
#: values the PNG specification lists for sRGB images.
CHRM_BT709 = (31270, 32900, 64000, 33000, 30000, 60000, 15000, 6000)


def encode_png(image: np.ndarray, bitdepth: int, encoding: str) -> bytes:
    """PNG file bytes of ``image``.

    Parameters
    ----------
    image : ndarray, shape (H, W, C), float32
        C in (1, 3, 4), values in [0, 1] (linear).
    bitdepth : {8, 16}
    encoding : {"linear", "srgb"}
        ``"srgb"`` applies the IEC 61966-2-1 curve to the colour channels before quantising.

    Returns
    -------
    bytes
    """
    height, width, channels = image.shape
    values = image.astype(np.float64)
    colour = slice(0, 3) if channels == 4 else slice(0, channels)
    if encoding == "srgb":
        values[:, :, colour] = srgb_encode(values[:, :, colour])
    maximum = (1 << bitdepth) - 1
    dtype = np.uint16 if bitdepth == 16 else np.uint8
    samples = np.round(values * maximum).astype(dtype).reshape(height, width * channels)
    writer = png.Writer(
        width,
        height,
        greyscale=channels == 1,
        alpha=channels == 4,
        bitdepth=bitdepth,
        compression=9,
    )
    stream = io.BytesIO()
    writer.write(stream, samples)
    chunks = list(png.Reader(bytes=stream.getvalue()).chunks())
    if encoding == "srgb":
        tags = [(b"sRGB", struct.pack(">B", 0)), (b"gAMA", struct.pack(">I", GAMA_SRGB))]
    else:
        tags = [(b"gAMA", struct.pack(">I", GAMA_LINEAR))]
    if channels != 1:
        tags.append((b"cHRM", struct.pack(">8I", *CHRM_BT709)))
    # The colour-space chunks must come before IDAT; right after IHDR is the usual place.
    chunks = chunks[:1] + tags + chunks[1:]
    output = io.BytesIO()
    png.write_chunks(output, chunks)
    return output.getvalue()


def png_encoding_tag(data: bytes) -> str | None:
    """``"srgb"`` or ``"linear"`` as the PNG's own chunks say, or ``None`` for an untagged PNG.

    Raises
    ------
    DermisError
        If the file is not a PNG, or declares a gamma that is neither 1.0 nor sRGB's 1/2.2.
    """
    try:
        chunks = {kind: body for kind, body in png.Reader(bytes=data).chunks()}
    except (png.Error, EOFError) as error:
        raise DermisError(f"not a readable PNG file: {error}") from None
    if b"sRGB" in chunks:
        return "srgb"
    if b"gAMA" in chunks:
        (gamma,) = struct.unpack(">I", chunks[b"gAMA"])
        if gamma == GAMA_LINEAR:
            return "linear"
        if gamma == GAMA_SRGB:
            return "srgb"
        raise DermisError(f"PNG declares file gamma {gamma / 100000:g}; dermis reads linear (gAMA 1.0) or sRGB PNGs")
    return None


def decode_png(data: bytes, encoding: str) -> tuple[np.ndarray, dict]:
    """Pixels of a PNG as linear float32 in [0, 1].

    Parameters
    ----------
    data : bytes
        Greyscale, RGB, RGBA or palette PNG of any bit depth.
    encoding : {"linear", "srgb"}
        How the samples are encoded (see :func:`png_encoding_tag`); sRGB samples are decoded with
        the inverse IEC 61966-2-1 curve (alpha excepted).

    Returns
    -------
    image : ndarray, shape (H, W, C), float32
    info : dict
        ``{"bitdepth": int, "encoding": str}``.
    """
    if data[:8] == PNG_SIGNATURE and data[12:16] == b"IHDR" and len(data) >= 24:
        declared_width, declared_height = struct.unpack(">II", data[16:24])
        check_image_size(declared_height, declared_width, "PNG file")
    try:
        width, height, rows, info = png.Reader(bytes=data).asDirect()
        samples = np.array([np.asarray(row) for row in rows], dtype=np.float64)
    except (png.Error, EOFError) as error:
        raise DermisError(f"not a readable PNG file: {error}") from None
    channels = info["planes"]
    if channels not in (1, 3, 4):
        raise DermisError(f"PNG has {channels} channels (grey with alpha?); dermis reads 1, 3 or 4")
    values = samples.reshape(height, width, channels) / ((1 << info["bitdepth"]) - 1)
    if encoding == "srgb":
        colour = slice(0, 3) if channels == 4 else slice(0, channels)
        values[:, :, colour] = srgb_decode(values[:, :, colour])
    return values.astype(np.float32), {"bitdepth": info["bitdepth"], "encoding": encoding}
