"""KTX2 files checked by a reader that is not dermis's: ktx-parse (npm), run with node.

The expected header, data format descriptor and texel values are written here from the KTX 2.0
and Khronos Data Format 1.3 specifications; tests/js/read_ktx2.mjs only parses.
"""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from _tools import tool
from dermis.io import write_texture

READER = Path(__file__).resolve().parents[1] / "js" / "read_ktx2.mjs"


def ktx_parse(path) -> dict:
    modules = READER.parent / "node_modules" / "ktx-parse"
    assert modules.is_dir(), "ktx-parse missing: run `npm ci` in tests/js (scripts/setup.sh does)"
    result = subprocess.run([tool("node"), str(READER), str(path)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def as_uint32(value: int) -> int:
    return value & 0xFFFFFFFF


@pytest.mark.parametrize(
    "fmt, vk_format, type_size",
    [("ktx2-half", 97, 2), ("ktx2-float", 109, 4)],
)
def test_header_dfd_and_texels(tmp_path, fmt, vk_format, type_size):
    rng = np.random.default_rng(5)
    data = rng.uniform(-2.0, 2.0, size=(3, 5, 4)).astype(np.float32)
    parsed = ktx_parse(write_texture(tmp_path / "t.ktx2", data, format=fmt))

    assert parsed["vkFormat"] == vk_format
    assert parsed["typeSize"] == type_size
    assert (parsed["pixelWidth"], parsed["pixelHeight"], parsed["pixelDepth"]) == (5, 3, 0)
    assert (parsed["layerCount"], parsed["faceCount"], parsed["levelCount"]) == (0, 1, 1)
    assert parsed["supercompressionScheme"] == 0
    texel_bytes = 4 * type_size
    assert parsed["levels"] == [{"byteLength": 15 * texel_bytes, "uncompressedByteLength": 15 * texel_bytes}]

    (dfd,) = parsed["dataFormatDescriptor"]
    assert (dfd["vendorId"], dfd["descriptorType"], dfd["versionNumber"]) == (0, 0, 2)
    assert dfd["colorModel"] == 1  # KHR_DF_MODEL_RGBSDA
    assert dfd["colorPrimaries"] == 1  # BT.709
    assert dfd["transferFunction"] == 1  # linear
    assert dfd["flags"] == 0  # straight alpha
    assert dfd["texelBlockDimension"] == [0, 0, 0, 0]  # 1x1x1x1, stored minus one
    assert dfd["bytesPlane"] == [texel_bytes, 0, 0, 0, 0, 0, 0, 0]
    bits = 8 * type_size
    channel_ids = [0, 1, 2, 15]
    assert len(dfd["samples"]) == 4
    for index, sample in enumerate(dfd["samples"]):
        assert sample["bitOffset"] == index * bits
        assert sample["bitLength"] == bits - 1  # stored minus one
        assert sample["channelType"] == channel_ids[index] | 0x40 | 0x80  # SIGNED | FLOAT
        assert sample["samplePosition"] == [0, 0, 0, 0]
        assert as_uint32(sample["sampleLower"]) == 0xBF800000  # -1.0f
        assert as_uint32(sample["sampleUpper"]) == 0x3F800000  # 1.0f

    assert parsed["keyValue"]["KTXorientation"] == "rd"
    assert parsed["keyValue"]["KTXwriter"].startswith("dermis ")
    # ktx-parse serialising what it parsed reproduces the file: offsets, padding and
    # alignment are laid out as its writer (following the specification) lays them out.
    assert parsed["rewrittenIdentical"] is True

    texels = np.asarray(parsed["texels"], dtype=np.float64).reshape(3, 5, 4)
    expected = data.astype(np.float16 if type_size == 2 else np.float32).astype(np.float64)
    np.testing.assert_array_equal(texels, expected)


def test_rgb_data_is_expanded_with_alpha_one(tmp_path):
    data = np.linspace(0.0, 1.0, 2 * 3 * 3, dtype=np.float32).reshape(2, 3, 3)
    parsed = ktx_parse(write_texture(tmp_path / "t.ktx2", data, format="ktx2-float"))
    texels = np.asarray(parsed["texels"], dtype=np.float32).reshape(2, 3, 4)
    np.testing.assert_array_equal(texels[..., :3], data)
    np.testing.assert_array_equal(texels[..., 3], 1.0)


def test_one_dimensional_lut_is_a_2d_texture_of_height_one(tmp_path):
    lut = np.linspace(0.0, 1.0, 64, dtype=np.float32)[:, None].repeat(3, axis=1)
    parsed = ktx_parse(write_texture(tmp_path / "t.ktx2", lut, format="ktx2-half"))
    assert (parsed["pixelWidth"], parsed["pixelHeight"]) == (64, 1)
    texels = np.asarray(parsed["texels"]).reshape(64, 4)
    np.testing.assert_array_equal(texels[:, 0], lut[:, 0].astype(np.float16).astype(np.float64))


@pytest.mark.parametrize("fmt, texel_bytes", [("ktx2-half", 8), ("ktx2-float", 16)])
def test_raw_layout_follows_the_specification(tmp_path, fmt, texel_bytes):
    """Offsets read at the positions the KTX 2.0 specification gives, without ktx-parse."""
    import struct

    raw = write_texture(tmp_path / "t.ktx2", np.zeros((2, 3, 4), np.float32), format=fmt).read_bytes()
    assert raw[:12] == b"\xabKTX 20\xbb\r\n\x1a\n"
    dfd_offset, dfd_length, kvd_offset, kvd_length = struct.unpack_from("<4I", raw, 48)
    sgd_offset, sgd_length = struct.unpack_from("<2Q", raw, 64)
    level_offset, level_length, uncompressed = struct.unpack_from("<3Q", raw, 80)
    assert dfd_offset == 104  # right after the one-entry level index
    assert struct.unpack_from("<I", raw, dfd_offset)[0] == dfd_length == 4 + 24 + 4 * 16
    assert kvd_offset == dfd_offset + dfd_length
    assert (sgd_offset, sgd_length) == (0, 0)
    assert level_offset % texel_bytes == 0 and level_offset % 4 == 0  # lcm(texel size, 4)
    assert level_offset >= kvd_offset + kvd_length
    assert level_length == uncompressed == 6 * texel_bytes
    assert level_offset + level_length == len(raw)
    keys, position = [], kvd_offset
    while position < kvd_offset + kvd_length:
        (length,) = struct.unpack_from("<I", raw, position)
        keys.append(raw[position + 4 : position + 4 + length].split(b"\0")[0])
        position += 4 + length + (-length % 4)
    assert position == kvd_offset + kvd_length
    assert keys == sorted(keys) == [b"KTXorientation", b"KTXwriter"]
