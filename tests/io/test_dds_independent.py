"""DDS files parsed here from the field offsets of Microsoft's DDS documentation.

Nothing is imported from dermis.io.dds: offsets, flags and enumerants are spelled out below from
"DDS_HEADER structure", "DDS_PIXELFORMAT structure", "DDS_HEADER_DXT10 structure" and the
DXGI_FORMAT enumeration. ImageMagick 6 (Debian 12) and Pillow do not read DX10 float DDS files
("image type not supported" / "Unimplemented DXGI format 10"), so they cannot serve as readers.
"""

import struct

import numpy as np
import pytest

from dermis.io import write_texture

# Byte offsets in the file (the 4-byte magic comes first, so DDS_HEADER starts at 4).
OFFSET = {
    "dwSize": 4,
    "dwFlags": 8,
    "dwHeight": 12,
    "dwWidth": 16,
    "dwPitchOrLinearSize": 20,
    "dwDepth": 24,
    "dwMipMapCount": 28,
    "ddspf.dwSize": 76,
    "ddspf.dwFlags": 80,
    "ddspf.dwFourCC": 84,
    "ddspf.dwRGBBitCount": 88,
    "dwCaps": 108,
    "dwCaps2": 112,
    "dxgiFormat": 128,
    "resourceDimension": 132,
    "miscFlag": 136,
    "arraySize": 140,
    "miscFlags2": 144,
}
DATA_OFFSET = 148
DDSD_CAPS, DDSD_HEIGHT, DDSD_WIDTH, DDSD_PITCH, DDSD_PIXELFORMAT = 0x1, 0x2, 0x4, 0x8, 0x1000
DDSD_LINEARSIZE = 0x80000
DDPF_FOURCC = 0x4
DDSCAPS_TEXTURE = 0x1000


def field(raw: bytes, name: str) -> int:
    return struct.unpack_from("<I", raw, OFFSET[name])[0]


@pytest.mark.parametrize(
    "fmt, dxgi, component",
    [("dds-half", 10, "<f2"), ("dds-float", 2, "<f4")],
)
@pytest.mark.parametrize("channels, alpha_mode", [(1, 3), (3, 3), (4, 4)])
def test_header_fields_and_texels(tmp_path, fmt, dxgi, component, channels, alpha_mode):
    rng = np.random.default_rng(channels)
    data = rng.uniform(-4.0, 4.0, size=(6, 9, channels)).astype(np.float32)
    raw = write_texture(tmp_path / "t.dds", data, format=fmt).read_bytes()

    assert raw[:4] == b"DDS "
    assert field(raw, "dwSize") == 124
    flags = field(raw, "dwFlags")
    required = DDSD_CAPS | DDSD_HEIGHT | DDSD_WIDTH | DDSD_PIXELFORMAT
    assert flags & required == required
    assert flags & DDSD_PITCH and not flags & DDSD_LINEARSIZE  # uncompressed: a pitch
    assert (field(raw, "dwHeight"), field(raw, "dwWidth")) == (6, 9)
    bytes_per_pixel = 4 * np.dtype(component).itemsize
    assert field(raw, "dwPitchOrLinearSize") == (9 * bytes_per_pixel * 8 + 7) // 8
    assert field(raw, "dwMipMapCount") in (0, 1)
    assert field(raw, "ddspf.dwSize") == 32
    assert field(raw, "ddspf.dwFlags") == DDPF_FOURCC
    assert raw[OFFSET["ddspf.dwFourCC"] : OFFSET["ddspf.dwFourCC"] + 4] == b"DX10"
    assert field(raw, "dwCaps") & DDSCAPS_TEXTURE
    assert field(raw, "dwCaps2") == 0  # not a cube map or volume
    assert field(raw, "dxgiFormat") == dxgi
    assert field(raw, "resourceDimension") == 3  # D3D10_RESOURCE_DIMENSION_TEXTURE2D
    assert field(raw, "miscFlag") == 0
    assert field(raw, "arraySize") == 1
    assert field(raw, "miscFlags2") == alpha_mode  # 3 opaque (A = 1 added), 4 custom (A is data)

    assert len(raw) == DATA_OFFSET + 6 * 9 * bytes_per_pixel
    texels = np.frombuffer(raw, dtype=component, offset=DATA_OFFSET).reshape(6, 9, 4)
    expected = data.astype(np.dtype(component)).astype(np.float32)
    if channels == 1:
        expected = np.repeat(expected, 3, axis=2)
    np.testing.assert_array_equal(texels[..., : expected.shape[2]], expected)
    if channels != 4:
        np.testing.assert_array_equal(texels[..., 3], 1.0)
