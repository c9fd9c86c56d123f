"""The Radiance .hdr reader, on files this test writes from the format description (Ward 1991)."""

import numpy as np
import pytest

from dermis import DermisError
from dermis.sh import read_environment, sh_project
from dermis.sh.rgbe import read_hdr, rgbe_to_float


def _encode_rgbe(image):
    """Float (H, W, 3) -> RGBE bytes (H, W, 4): e = ceil(log2(max)) + 128, m = floor(v / 2^(e-136))."""
    peak = image.max(axis=-1)
    out = np.zeros(image.shape[:2] + (4,), dtype=np.uint8)
    lit = peak > 1e-32
    mantissa, exponent = np.frexp(peak[lit])  # peak = mantissa 2^exponent, mantissa in [0.5, 1)
    scale = 256.0 / np.ldexp(1.0, exponent)
    out[lit, :3] = np.floor(image[lit] * scale[:, None]).astype(np.uint8)
    out[lit, 3] = exponent + 128
    return out


def _rle_component(values):
    """Run-length packets of one component of a scanline: runs of >= 4 equal bytes, else literals."""
    out = bytearray()
    i, n = 0, len(values)
    while i < n:
        run = 1
        while i + run < n and run < 127 and values[i + run] == values[i]:
            run += 1
        if run >= 4:
            out += bytes([128 + run, values[i]])
            i += run
            continue
        start = i
        while i < n and i - start < 128:
            if i + 3 < n and values[i] == values[i + 1] == values[i + 2] == values[i + 3]:
                break
            i += 1
        out += bytes([i - start]) + bytes(values[start:i])
    return bytes(out)


def _write_hdr(path, image, rle=True, exposure=None, orientation="-Y"):
    rgbe = _encode_rgbe(image)
    h, w = image.shape[:2]
    header = b"#?RADIANCE\n# written by the dermis test\nFORMAT=32-bit_rle_rgbe\n"
    if exposure is not None:
        header += f"EXPOSURE={exposure}\n".encode()
    header += f"\n{orientation} {h} +X {w}\n".encode()
    rows = rgbe if orientation == "-Y" else rgbe[::-1]
    body = bytearray()
    for row in rows:
        if rle:
            body += bytes([2, 2, w >> 8, w & 255])
            for component in range(4):
                body += _rle_component(row[:, component].tolist())
        else:
            body += row.tobytes()
    path.write_bytes(header + bytes(body))
    return rgbe_to_float(rgbe)


@pytest.fixture
def image():
    rng = np.random.default_rng(11)
    img = rng.lognormal(sigma=2.0, size=(7, 40, 3)).astype(np.float32)
    img[2, 5:30] = [0.25, 0.5, 1.0]  # long runs for the run-length packets
    img[4, :] = 0.0
    return img


@pytest.mark.parametrize("rle", [True, False])
def test_reads_what_the_spec_writes(tmp_path, image, rle):
    expected = _write_hdr(tmp_path / "a.hdr", image, rle=rle)
    got = read_hdr(tmp_path / "a.hdr")
    assert got.shape == image.shape and got.dtype == np.float32
    np.testing.assert_array_equal(got, expected)
    # RGBE keeps 8 mantissa bits of the largest channel
    big = image.max(axis=-1, keepdims=True)
    assert np.all(np.abs(got - image) <= big / 128 + 1e-30)


def test_decoding_rule():
    # (m + 0.5) 2^(e - 136); e = 0 is black
    np.testing.assert_array_equal(rgbe_to_float([[128, 64, 0, 129]]), [[(128.5) / 128, 64.5 / 128, 0.5 / 128]])
    np.testing.assert_array_equal(rgbe_to_float([[200, 10, 3, 0]]), [[0, 0, 0]])


def test_exposure_and_bottom_up_files(tmp_path, image):
    expected = _write_hdr(tmp_path / "e.hdr", image, exposure=2.0)
    np.testing.assert_allclose(read_hdr(tmp_path / "e.hdr"), expected / 2.0, rtol=1e-7)
    expected = _write_hdr(tmp_path / "b.hdr", image, orientation="+Y")
    np.testing.assert_array_equal(read_hdr(tmp_path / "b.hdr"), expected)


def test_projection_from_a_file(tmp_path):
    env = np.ones((16, 32, 3), dtype=np.float32)
    _write_hdr(tmp_path / "white.hdr", env)
    sh = sh_project(tmp_path / "white.hdr")
    assert sh[0, 0] == pytest.approx(2 * np.sqrt(np.pi) * (1 + 0.5 / 128), rel=1e-6)  # (128 + 0.5)/128
    assert read_environment(tmp_path / "white.hdr").shape == (16, 32, 3)


def test_broken_files_are_rejected(tmp_path, image):
    path = tmp_path / "x.hdr"
    _write_hdr(path, image)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 20])
    with pytest.raises(DermisError, match="ends inside"):
        read_hdr(path)
    path.write_bytes(b"P6\n2 2\n255\n" + bytes(12))
    with pytest.raises(DermisError, match="not a Radiance"):
        read_hdr(path)
    path.write_bytes(data.replace(b"32-bit_rle_rgbe", b"32-bit_rle_xyze"))
    with pytest.raises(DermisError, match="not supported"):
        read_hdr(path)
    path.write_bytes(data.replace(b"-Y 7 +X 40", b"+X 40 -Y 7"))
    with pytest.raises(DermisError, match="supported"):
        read_hdr(path)
    with pytest.raises(DermisError, match="not found"):
        read_hdr(tmp_path / "missing.hdr")
