"""KTX 2.0 files with uncompressed float texels: VK_FORMAT_R16G16B16A16_SFLOAT or R32G32B32A32_SFLOAT.

Written from the Khronos specifications, field by field. Layout of the file (all integers
little-endian):

====================  =============================================================
offset 0, 12 bytes    identifier ``«KTX 20»\\r\\n\\x1A\\n``
offset 12, 36 bytes   header: vkFormat, typeSize, pixelWidth, pixelHeight, pixelDepth,
                      layerCount, faceCount, levelCount, supercompressionScheme (UInt32 each)
offset 48, 32 bytes   index: dfdByteOffset, dfdByteLength, kvdByteOffset, kvdByteLength (UInt32),
                      sgdByteOffset, sgdByteLength (UInt64)
offset 80, 24 bytes   level index for the one level: byteOffset, byteLength,
                      uncompressedByteLength (UInt64)
offset 104            data format descriptor: dfdTotalSize (UInt32) and one basic descriptor
then                  key/value data, entries sorted by key, each padded to 4 bytes
then                  the level's texels, aligned to lcm(texel size, 4) bytes
====================  =============================================================

The basic data format descriptor (Khronos Data Format Specification 1.3, section 5) says: Khronos
vendor, basic type, version 2, colour model RGBSDA, BT.709 primaries, linear transfer, straight
alpha, a 1x1x1x1 texel block of 8 (half) or 16 (float) bytes in plane 0, and four samples R, G, B,
A (channel ids 0, 1, 2, 15) with the SIGNED and FLOAT qualifiers, bit offsets 0/16/32/48 (or
0/32/64/96), and sampleLower/sampleUpper the float32 bit patterns of -1.0 and 1.0, as the
specification prescribes for float samples (the nominal range, not a clamp).

Images are 2-D (a 1-D LUT has pixelHeight 1), one level, one face, no array, no
supercompression. Key/value data: ``KTXorientation`` = ``"rd"`` (x to the right, y down: row 0
is the top row, the file order) and ``KTXwriter``. RGBA only: 1 and 3 channel data are expanded
(1 channel replicated to R, G, B; A = 1) and the sidecar records it.

References
----------
Khronos Group (2020), "KTX File Format Specification, version 2.0": File Structure, Header,
Index, Level Index, Data Format Descriptor, Key/Value Data, the KTXorientation and KTXwriter keys,
and Mip Level Alignment.
Khronos Group (2019), "Khronos Data Format Specification 1.3", section 5, the Khronos basic
data format descriptor block (including sampleLower and sampleUpper for float samples).
"""

from __future__ import annotations

import struct

import numpy as np

from dermis.errors import DermisError

IDENTIFIER = bytes([0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A])

#: Vulkan format numbers (VkFormat enumeration, Vulkan 1.0 specification).
VK_FORMAT_R16G16B16A16_SFLOAT = 97
VK_FORMAT_R32G32B32A32_SFLOAT = 109
VK_FORMAT_NAMES = {
    VK_FORMAT_R16G16B16A16_SFLOAT: "VK_FORMAT_R16G16B16A16_SFLOAT",
    VK_FORMAT_R32G32B32A32_SFLOAT: "VK_FORMAT_R32G32B32A32_SFLOAT",
}

#: vkFormat by pixel type, with the component dtype (typeSize is its itemsize).
PIXEL_TYPES: dict[str, tuple[int, np.dtype]] = {
    "half": (VK_FORMAT_R16G16B16A16_SFLOAT, np.dtype("<f2")),
    "float": (VK_FORMAT_R32G32B32A32_SFLOAT, np.dtype("<f4")),
}

# Khronos Data Format Specification 1.3 enumerants used by the descriptor.
_KHR_DF_VENDORID_KHRONOS = 0
_KHR_DF_DESCRIPTORTYPE_BASICFORMAT = 0
_KHR_DF_VERSIONNUMBER_1_3 = 2
_KHR_DF_MODEL_RGBSDA = 1
_KHR_DF_PRIMARIES_BT709 = 1
_KHR_DF_TRANSFER_LINEAR = 1
_KHR_DF_FLAG_ALPHA_STRAIGHT = 0
_KHR_DF_SAMPLE_DATATYPE_SIGNED = 0x40
_KHR_DF_SAMPLE_DATATYPE_FLOAT = 0x80
_CHANNEL_IDS = (0, 1, 2, 15)  # R, G, B, A in the RGBSDA model
_FLOAT32_MINUS_ONE = 0xBF800000
_FLOAT32_ONE = 0x3F800000

_HEADER = struct.Struct("<9I")
_INDEX = struct.Struct("<4I2Q")
_LEVEL = struct.Struct("<3Q")
_DFD_START = len(IDENTIFIER) + _HEADER.size + _INDEX.size + _LEVEL.size  # 104

#: Largest width or height written: D3D11's and most engines' 2-D texture limit, 16384.
MAX_DIMENSION = 16384


def data_format_descriptor(component: np.dtype) -> bytes:
    """The DFD (dfdTotalSize then one basic descriptor block) of a 4-sample RGBA float format."""
    bits = component.itemsize * 8
    block_size = 24 + 16 * 4
    words = [
        _KHR_DF_VENDORID_KHRONOS | (_KHR_DF_DESCRIPTORTYPE_BASICFORMAT << 17),
        _KHR_DF_VERSIONNUMBER_1_3 | (block_size << 16),
        _KHR_DF_MODEL_RGBSDA
        | (_KHR_DF_PRIMARIES_BT709 << 8)
        | (_KHR_DF_TRANSFER_LINEAR << 16)
        | (_KHR_DF_FLAG_ALPHA_STRAIGHT << 24),
        0,  # texelBlockDimension0..3 store size - 1: a 1x1x1x1 block
        4 * component.itemsize,  # bytesPlane0; planes 1..3 are 0
        0,  # bytesPlane4..7
    ]
    qualifiers = _KHR_DF_SAMPLE_DATATYPE_SIGNED | _KHR_DF_SAMPLE_DATATYPE_FLOAT
    for index, channel in enumerate(_CHANNEL_IDS):
        channel_type = channel | qualifiers
        words += [
            (index * bits) | ((bits - 1) << 16) | (channel_type << 24),
            0,  # samplePosition0..3: the sample sits at the texel block's origin
            _FLOAT32_MINUS_ONE,
            _FLOAT32_ONE,
        ]
    body = struct.pack(f"<{len(words)}I", *words)
    return struct.pack("<I", 4 + len(body)) + body


def key_value_data(entries: dict[str, str]) -> bytes:
    """Key/value data: entries sorted by key, values NUL-terminated UTF-8, each padded to 4 bytes."""
    output = bytearray()
    for key in sorted(entries, key=lambda k: k.encode("utf-8")):
        pair = key.encode("utf-8") + b"\0" + entries[key].encode("utf-8") + b"\0"
        output += struct.pack("<I", len(pair)) + pair
        output += b"\0" * (-len(pair) % 4)
    return bytes(output)


def encode_ktx2(rgba: np.ndarray, pixel_type: str, writer: str) -> bytes:
    """KTX2 file bytes of an RGBA image.

    Parameters
    ----------
    rgba : ndarray, shape (H, W, 4), float32
        Finite; within the half range for ``pixel_type="half"``.
    pixel_type : {"half", "float"}
    writer : str
        The ``KTXwriter`` value, e.g. ``"dermis 0.1.0"``.

    Returns
    -------
    bytes
    """
    height, width, _ = rgba.shape
    if width > MAX_DIMENSION or height > MAX_DIMENSION:
        raise DermisError(f"KTX2 textures are at most {MAX_DIMENSION} texels a side, not {width}x{height}")
    vk_format, component = PIXEL_TYPES[pixel_type]
    texels = np.ascontiguousarray(rgba, dtype=component).tobytes()
    dfd = data_format_descriptor(component)
    kvd = key_value_data({"KTXorientation": "rd", "KTXwriter": writer})
    kvd_offset = _DFD_START + len(dfd)
    alignment = 4 * component.itemsize  # lcm(texel block size, 4): the block is 8 or 16 bytes
    level_offset = kvd_offset + len(kvd)
    level_offset += -level_offset % alignment
    header = _HEADER.pack(vk_format, component.itemsize, width, height, 0, 0, 1, 1, 0)
    index = _INDEX.pack(_DFD_START, len(dfd), kvd_offset, len(kvd), 0, 0)
    level = _LEVEL.pack(level_offset, len(texels), len(texels))
    prefix = IDENTIFIER + header + index + level + dfd + kvd
    return prefix + b"\0" * (level_offset - len(prefix)) + texels


def decode_ktx2(data: bytes) -> tuple[np.ndarray, dict]:
    """Texels of a KTX2 file in one of the two formats above, as float32.

    Parameters
    ----------
    data : bytes

    Returns
    -------
    image : ndarray, shape (H, W, 4), float32
        Level 0; a file with pixelHeight 0 (a 1-D texture) gives H = 1.
    info : dict
        ``{"pixel_type": str, "vk_format": int, "key_value": {key: value}}``.

    Raises
    ------
    DermisError
        If the bytes are not KTX2 or hold a format, layout or supercompression dermis does not write.
    """
    if len(data) < _DFD_START or data[: len(IDENTIFIER)] != IDENTIFIER:
        raise DermisError("not a KTX2 file (identifier missing)")
    fields = _HEADER.unpack_from(data, len(IDENTIFIER))
    vk_format, type_size, width, height, depth, layers, faces, levels, scheme = fields
    by_format = {number: (name, dtype) for name, (number, dtype) in PIXEL_TYPES.items()}
    if vk_format not in by_format:
        raise DermisError(
            f"KTX2 vkFormat {vk_format} is not one dermis reads (97 R16G16B16A16_SFLOAT, 109 R32G32B32A32_SFLOAT)"
        )
    if scheme != 0 or depth > 1 or layers > 1 or faces != 1:
        raise DermisError("dermis reads plain 2-D KTX2 textures (no supercompression, cube or array)")
    pixel_type, component = by_format[vk_format]
    _, _, kvd_offset, kvd_length, _, _ = _INDEX.unpack_from(data, len(IDENTIFIER) + _HEADER.size)
    level_index_start = len(IDENTIFIER) + _HEADER.size + _INDEX.size
    level_offset, level_length, _ = _LEVEL.unpack_from(data, level_index_start)
    rows = max(height, 1)
    expected = rows * width * 4 * component.itemsize
    truncated = level_offset + level_length > len(data)
    if level_length != expected or truncated or type_size != component.itemsize:
        raise DermisError("KTX2 level 0 does not match its header (truncated or malformed file)")
    texels = np.frombuffer(data, dtype=component, count=rows * width * 4, offset=level_offset)
    key_value = {}
    position, end = kvd_offset, kvd_offset + kvd_length
    while position + 4 <= end:
        (length,) = struct.unpack_from("<I", data, position)
        key, _, value = data[position + 4 : position + 4 + length].partition(b"\0")
        key_value[key.decode("utf-8", "replace")] = value.rstrip(b"\0").decode("utf-8", "replace")
        position += 4 + length + (-length % 4)
    image = texels.reshape(rows, width, 4).astype(np.float32)
    return image, {"pixel_type": pixel_type, "vk_format": vk_format, "key_value": key_value}
