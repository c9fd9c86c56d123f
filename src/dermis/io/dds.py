"""DirectDraw Surface files with the DX10 header: DXGI_FORMAT_R16G16B16A16_FLOAT or R32G32B32A32_FLOAT.

Written from Microsoft's DDS reference (DDS_HEADER, DDS_PIXELFORMAT, DDS_HEADER_DXT10). Layout,
all fields little-endian UInt32:

===========  ========================================================================
offset 0     magic ``"DDS "``
offset 4     DDS_HEADER, 124 bytes: dwSize 124, dwFlags, dwHeight, dwWidth,
             dwPitchOrLinearSize, dwDepth, dwMipMapCount, dwReserved1[11], then
             DDS_PIXELFORMAT at offset 76 (dwSize 32, dwFlags, dwFourCC, dwRGBBitCount,
             four masks), dwCaps, dwCaps2, dwCaps3, dwCaps4, dwReserved2
offset 128   DDS_HEADER_DXT10, 20 bytes: dxgiFormat, resourceDimension, miscFlag,
             arraySize, miscFlags2
offset 148   the texels, rows top to bottom, no padding between rows
===========  ========================================================================

Flags: DDSD_CAPS | DDSD_HEIGHT | DDSD_WIDTH | DDSD_PIXELFORMAT, plus DDSD_PITCH because the
format is uncompressed, with the pitch ``(width * bits_per_pixel + 7) // 8`` as Microsoft
defines it for uncompressed formats; no mipmap flag (one level; dwMipMapCount is 1). The pixel
format has DDPF_FOURCC with the FourCC ``"DX10"``; dwCaps is DDSCAPS_TEXTURE. The DX10 header
gives the DXGI format, D3D10_RESOURCE_DIMENSION_TEXTURE2D (3), arraySize 1 and the alpha mode in
miscFlags2: DDS_ALPHA_MODE_OPAQUE (3) when dermis filled A with 1, DDS_ALPHA_MODE_CUSTOM (4) when
the fourth channel is data rather than coverage.

RGBA only: 1 and 3 channel data are expanded (1 channel replicated to R, G, B; A = 1), and the
sidecar records it. A 1-D LUT is a 2-D texture of height 1.

References
----------
Microsoft, "DDS_HEADER structure", "DDS_PIXELFORMAT structure", "DDS_HEADER_DXT10 structure" and
"Programming Guide for DDS" (Win32 Direct3D 11 documentation, learn.microsoft.com).
Microsoft, "DXGI_FORMAT enumeration" (dxgiformat.h): R32G32B32A32_FLOAT = 2,
R16G16B16A16_FLOAT = 10.
"""

from __future__ import annotations

import struct

import numpy as np

from dermis.errors import DermisError

MAGIC = b"DDS "

#: DXGI format numbers (DXGI_FORMAT enumeration).
DXGI_FORMAT_R32G32B32A32_FLOAT = 2
DXGI_FORMAT_R16G16B16A16_FLOAT = 10
DXGI_FORMAT_NAMES = {
    DXGI_FORMAT_R32G32B32A32_FLOAT: "DXGI_FORMAT_R32G32B32A32_FLOAT",
    DXGI_FORMAT_R16G16B16A16_FLOAT: "DXGI_FORMAT_R16G16B16A16_FLOAT",
}

#: DXGI format by pixel type, with the component dtype.
PIXEL_TYPES: dict[str, tuple[int, np.dtype]] = {
    "half": (DXGI_FORMAT_R16G16B16A16_FLOAT, np.dtype("<f2")),
    "float": (DXGI_FORMAT_R32G32B32A32_FLOAT, np.dtype("<f4")),
}

DDSD_CAPS = 0x1
DDSD_HEIGHT = 0x2
DDSD_WIDTH = 0x4
DDSD_PITCH = 0x8
DDSD_PIXELFORMAT = 0x1000
DDPF_FOURCC = 0x4
DDSCAPS_TEXTURE = 0x1000
D3D10_RESOURCE_DIMENSION_TEXTURE2D = 3
DDS_ALPHA_MODE_OPAQUE = 3
DDS_ALPHA_MODE_CUSTOM = 4

_HEADER = struct.Struct("<7I44x8I5I")  # DDS_HEADER: 7 fields, dwReserved1, DDS_PIXELFORMAT, caps..
_DXT10 = struct.Struct("<5I")
_DATA_START = len(MAGIC) + _HEADER.size + _DXT10.size  # 148

#: Largest width or height written: D3D11_REQ_TEXTURE2D_U_OR_V_DIMENSION, 16384.
MAX_DIMENSION = 16384


def encode_dds(rgba: np.ndarray, pixel_type: str, alpha_is_opaque: bool) -> bytes:
    """DDS (DX10 header) file bytes of an RGBA image.

    Parameters
    ----------
    rgba : ndarray, shape (H, W, 4), float32
        Finite; within the half range for ``pixel_type="half"``.
    pixel_type : {"half", "float"}
    alpha_is_opaque : bool
        True when A is the constant 1 that dermis added (alpha mode OPAQUE), False when it is data
        (alpha mode CUSTOM).

    Returns
    -------
    bytes
    """
    height, width, _ = rgba.shape
    if width > MAX_DIMENSION or height > MAX_DIMENSION:
        raise DermisError(f"DDS textures are at most {MAX_DIMENSION} texels a side, not {width}x{height}")
    dxgi_format, component = PIXEL_TYPES[pixel_type]
    bits_per_pixel = 4 * 8 * component.itemsize
    pitch = (width * bits_per_pixel + 7) // 8
    header = _HEADER.pack(
        124,
        DDSD_CAPS | DDSD_HEIGHT | DDSD_WIDTH | DDSD_PITCH | DDSD_PIXELFORMAT,
        height,
        width,
        pitch,
        0,  # dwDepth: not a volume texture
        1,  # dwMipMapCount: one level
        32,  # DDS_PIXELFORMAT.dwSize
        DDPF_FOURCC,
        int.from_bytes(b"DX10", "little"),
        0,
        0,
        0,
        0,
        0,  # dwRGBBitCount and the masks: unused with a FourCC
        DDSCAPS_TEXTURE,
        0,
        0,
        0,
        0,  # dwCaps2 (no cube map or volume), dwCaps3, dwCaps4, dwReserved2
    )
    alpha_mode = DDS_ALPHA_MODE_OPAQUE if alpha_is_opaque else DDS_ALPHA_MODE_CUSTOM
    dxt10 = _DXT10.pack(dxgi_format, D3D10_RESOURCE_DIMENSION_TEXTURE2D, 0, 1, alpha_mode)
    texels = np.ascontiguousarray(rgba, dtype=component).tobytes()
    return MAGIC + header + dxt10 + texels


def decode_dds(data: bytes) -> tuple[np.ndarray, dict]:
    """Texels of a DX10 DDS file in one of the two formats above, as float32.

    Parameters
    ----------
    data : bytes

    Returns
    -------
    image : ndarray, shape (H, W, 4), float32
        The top mip level.
    info : dict
        ``{"pixel_type": str, "dxgi_format": int, "alpha_mode": int}``.

    Raises
    ------
    DermisError
        If the bytes are not a DDS file with a DX10 header in one of those formats.
    """
    if len(data) < _DATA_START or data[:4] != MAGIC:
        raise DermisError("not a DDS file with a DX10 header (magic or header missing)")
    fields = _HEADER.unpack_from(data, len(MAGIC))
    size, _, height, width = fields[:4]
    fourcc = fields[9]
    if size != 124 or fourcc != int.from_bytes(b"DX10", "little"):
        raise DermisError("dermis reads DDS files with the DX10 extended header only")
    dxt10 = _DXT10.unpack_from(data, len(MAGIC) + _HEADER.size)
    dxgi_format, dimension, _, array_size, alpha_mode = dxt10
    by_format = {number: (name, dtype) for name, (number, dtype) in PIXEL_TYPES.items()}
    if dxgi_format not in by_format:
        raise DermisError(
            f"DDS DXGI format {dxgi_format} is not one dermis reads (10 R16G16B16A16_FLOAT, 2 R32G32B32A32_FLOAT)"
        )
    if dimension != D3D10_RESOURCE_DIMENSION_TEXTURE2D or array_size != 1:
        raise DermisError("dermis reads single 2-D DDS textures (no arrays, cube maps or volumes)")
    pixel_type, component = by_format[dxgi_format]
    count = height * width * 4
    if len(data) < _DATA_START + count * component.itemsize:
        raise DermisError("DDS file is shorter than its header says (truncated)")
    texels = np.frombuffer(data, dtype=component, count=count, offset=_DATA_START)
    image = texels.reshape(height, width, 4).astype(np.float32)
    return image, {"pixel_type": pixel_type, "dxgi_format": dxgi_format, "alpha_mode": alpha_mode}
