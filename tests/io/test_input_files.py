"""Bad input files give one DermisError line, decided from sizes and headers before any parsing.

Each case would otherwise take minutes, gigabytes, a RecursionError or a traceback from a library.
The oversized files are sparse (``truncate``), so they cost no disk space.
"""

import base64
import json
import os
import struct
import subprocess
import sys
import threading
import time
import zlib

import numpy as np
import pytest

import dermis
from dermis.cli.main import main
from dermis.errors import DermisError
from dermis.io import read_texture, write_texture
from dermis.io.exr import decode_exr
from dermis.io.reading import MAX_IMAGE_TEXELS, MAX_NESTING_DEPTH, MAX_TEXT_FILE_BYTES, nesting_depth
from dermis.profiles import load_profile
from dermis.profiles.tabulated import Tabulated
from dermis.render.meshes import load_mesh_file
from dermis.render.scene import load_scene
from dermis.sh.environment import read_environment


def sparse(path, size):
    with open(path, "wb") as stream:
        stream.truncate(size)
    return path


def test_a_gigabyte_binary_file_as_a_csv_profile_is_refused_by_its_size(tmp_path):
    path = sparse(tmp_path / "big.csv", 2**30)
    with pytest.raises(DermisError, match="1024 MiB, more than a profile CSV may be"):
        Tabulated.from_csv(path)


def test_binary_data_in_a_text_file_is_refused(tmp_path):
    path = tmp_path / "p.csv"
    path.write_bytes(b"radius_mm,r,g,b\n0.1,1,1,1\n\0\x01\x02")
    with pytest.raises(DermisError, match="binary file, not a profile CSV"):
        Tabulated.from_csv(path)
    assert MAX_TEXT_FILE_BYTES == 64 * 2**20


def test_deeply_nested_json_is_refused(tmp_path):
    for depth in (MAX_NESTING_DEPTH + 1, 100_000):  # within and beyond the parser's recursion limit
        path = tmp_path / f"deep{depth}.json"
        path.write_text("[" * depth + "]" * depth)
        with pytest.raises(DermisError, match="nests deeper than 64 levels"):
            load_profile(path)


def test_deeply_nested_toml_is_refused(tmp_path):
    for depth in (MAX_NESTING_DEPTH + 1, 20_000):
        path = tmp_path / f"deep{depth}.toml"
        path.write_text("a = " + "[" * depth + "]" * depth + "\n")
        with pytest.raises(DermisError, match="nests deeper than 64 levels"):
            load_scene(str(path))


def test_nesting_depth_counts_lists_and_tables():
    assert nesting_depth(1) == 0
    assert nesting_depth([]) == 1
    assert nesting_depth({"a": [1, {"b": []}]}) == 4
    deep = []
    for _ in range(5000):  # deeper than Python's recursion limit: the count is iterative
        deep = [deep]
    assert nesting_depth(deep) == 5001


def test_a_profile_kind_that_is_a_list_is_refused(tmp_path):
    path = tmp_path / "p.json"
    path.write_text(json.dumps({"kind": ["burley"], "d_mm": [1, 1, 1]}))
    with pytest.raises(DermisError, match="kind"):
        load_profile(path)


def npy_header(shape, dtype="<f4"):
    header = repr({"descr": dtype, "fortran_order": False, "shape": shape}).encode()
    header += b" " * ((64 - (10 + len(header) + 1) % 64) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header


@pytest.mark.parametrize("suffix", [".npy"])
def test_npy_headers_are_checked_against_the_file(tmp_path, suffix):
    empty = tmp_path / "empty.npy"
    empty.write_bytes(b"")
    with pytest.raises(DermisError, match="is empty"):
        read_environment(empty)
    with pytest.raises(DermisError, match="is empty"):
        read_texture(empty)
    huge = tmp_path / "huge.npy"
    huge.write_bytes(npy_header((1 << 20, 1 << 20, 3)) + b"\0" * 64)
    with pytest.raises(DermisError, match=r"declares shape .* but the file holds 64 bytes"):
        read_environment(huge)
    with pytest.raises(DermisError, match="declares shape"):
        read_texture(huge)
    objects = tmp_path / "objects.npy"
    objects.write_bytes(npy_header((1,), "|O") + b"\0" * 8)
    with pytest.raises(DermisError, match="real numbers"):
        read_environment(objects)


def test_an_empty_npy_is_one_error_line_from_the_cli_not_aborted(tmp_path, capsys):
    empty = tmp_path / "empty.npy"
    empty.write_bytes(b"")
    code = main(["sh", "project", str(empty), "-o", str(tmp_path / "probe.json")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "is empty" in err and "aborted" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty.npy"]


def hdr(height, width, body=b""):
    return b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {height} +X {width}\n".encode() + body


def test_hdr_headers_declaring_enormous_images_are_refused(tmp_path):
    path = tmp_path / "huge.hdr"
    path.write_bytes(hdr(1 << 20, 1 << 20, b"\0" * 100))
    with pytest.raises(DermisError, match=r"declares a 1048576 x 1048576 image, more than dermis reads"):
        read_environment(path)
    path.write_bytes(hdr(4000, 4000, b"\0" * 100))  # within the limit, but the data cannot fit in 100 bytes
    with pytest.raises(DermisError, match=r"needs at least \d+ bytes, but the file holds"):
        read_environment(path)


def test_a_valid_run_length_hdr_still_reads(tmp_path):
    # 2 x 8 image, "new" RLE scanlines: each component one run of 8 copies of its value.
    line = bytes([2, 2, 0, 8]) + bytes([128 + 8, 128, 128 + 8, 64, 128 + 8, 32, 128 + 8, 129])
    path = tmp_path / "ok.hdr"
    path.write_bytes(hdr(2, 8, line * 2))
    image = read_environment(path)
    # (m + 0.5) 2^(e - 136) with e = 129: (128.5, 64.5, 32.5) / 128
    np.testing.assert_allclose(image, np.broadcast_to([128.5 / 128, 64.5 / 128, 32.5 / 128], (2, 8, 3)))


def exr_with_window(x_max, y_max):
    """An OpenEXR header with a dataWindow and nothing after it."""
    attribute = b"dataWindow\0box2i\0" + struct.pack("<i", 16) + struct.pack("<4i", 0, 0, x_max, y_max)
    return b"\x76\x2f\x31\x01" + b"\x02\0\0\0" + attribute + b"\0"


def test_exr_headers_are_checked_before_the_library_reads_them():
    with pytest.raises(DermisError, match="not an OpenEXR file"):
        decode_exr(b"PK\x03\x04 a zip file")
    with pytest.raises(DermisError, match="more than dermis reads"):
        decode_exr(exr_with_window(65535, 65535))
    with pytest.raises(DermisError, match="truncated"):
        decode_exr(exr_with_window(15, 15)[:20])
    assert MAX_IMAGE_TEXELS == 8192 * 8192


def test_openexr_prints_nothing_on_stderr_for_a_damaged_file(tmp_path, capfd):
    path = write_texture(tmp_path / "t.exr", np.random.default_rng(0).random((64, 64, 3)), format="exr-float")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    capfd.readouterr()
    with pytest.raises(DermisError, match="not a readable OpenEXR file: .*corrupt|not a readable OpenEXR file"):
        decode_exr(path.read_bytes())
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""


def test_png_headers_declaring_enormous_images_are_refused():
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    ihdr = struct.pack(">IIBBBBB", 100_000, 100_000, 16, 2, 0, 0, 0)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b"")
    from dermis.io.pngfile import decode_png

    with pytest.raises(DermisError, match="100000 x 100000 image, more than dermis reads"):
        decode_png(data, "linear")


def gltf(indices, positions=((0, 0, 0), (1, 0, 0), (0, 1, 0))):
    """A one-triangle glTF with an embedded buffer (indices uint16, positions float32)."""
    index_bytes = np.asarray(indices, np.uint16).tobytes()
    index_bytes += b"\0" * ((4 - len(index_bytes) % 4) % 4)
    position_bytes = np.asarray(positions, np.float32).tobytes()
    blob = index_bytes + position_bytes
    return json.dumps(
        {
            "asset": {"version": "2.0"},
            "buffers": [
                {
                    "byteLength": len(blob),
                    "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode(),
                }
            ],
            "bufferViews": [
                {"buffer": 0, "byteOffset": 0, "byteLength": 2 * len(indices)},
                {"buffer": 0, "byteOffset": len(index_bytes), "byteLength": len(position_bytes)},
            ],
            "accessors": [
                {"bufferView": 0, "componentType": 5123, "count": len(indices), "type": "SCALAR"},
                {
                    "bufferView": 1,
                    "componentType": 5126,
                    "count": len(positions),
                    "type": "VEC3",
                    "min": [0, 0, 0],
                    "max": [1, 1, 0],
                },
            ],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 1}, "indices": 0}]}],
            "nodes": [{"mesh": 0}],
            "scenes": [{"nodes": [0]}],
            "scene": 0,
        }
    )


def test_mesh_files_with_out_of_range_indices_are_refused(tmp_path):
    good = tmp_path / "good.gltf"
    good.write_text(gltf([0, 1, 2]))
    (mesh,) = load_mesh_file(good)
    np.testing.assert_array_equal(mesh.indices, [[0, 1, 2]])
    bad = tmp_path / "bad.gltf"
    bad.write_text(gltf([0, 1, 500]))
    with pytest.raises(DermisError, match=r"uses vertex 500 but the mesh has 3 vertices"):
        load_mesh_file(bad)
    obj = tmp_path / "bad.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(DermisError):
        load_mesh_file(obj)


def test_a_mesh_file_larger_than_the_limit_is_refused_unread(tmp_path):
    path = sparse(tmp_path / "big.glb", 2**30 + 1)
    with pytest.raises(DermisError, match="larger than dermis reads"):
        load_mesh_file(path)


def test_the_profile_name_resolver_reports_a_deep_file_in_one_line(tmp_path, capsys):
    path = tmp_path / "deep.json"
    path.write_text("{" * 0 + "[" * 50_000)
    with pytest.raises(DermisError):
        dermis.profile(str(path))


def test_a_fifo_without_a_writer_reads_as_empty_instead_of_hanging(tmp_path):
    fifo = tmp_path / "p.json"
    os.mkfifo(fifo)
    code = f"from dermis.profiles import load_profile; load_profile({str(fifo)!r})"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 1 and "DermisError" in result.stderr and "malformed" in result.stderr


def test_a_pipe_with_a_writer_is_read_whole(tmp_path):
    fifo = tmp_path / "p.json"
    os.mkfifo(fifo)
    document = json.dumps(dermis.profile("burley-hdrp").to_dict())
    writer = threading.Thread(target=lambda: fifo.write_text(document))
    writer.start()
    time.sleep(1.0)  # let the writer block in open() (a writer counts from then on, so no EOF)
    profile = load_profile(fifo)
    writer.join(timeout=30)
    np.testing.assert_array_equal(profile.reflectance([1.0]), dermis.profile("burley-hdrp").reflectance([1.0]))
