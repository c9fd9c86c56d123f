"""Bad input raises DermisError with a useful message and leaves no file behind."""

import json
import os

import numpy as np
import pytest

from dermis.errors import DermisError
from dermis.io import atomic, read_texture, write_output, write_texture


def good(channels=3):
    return np.full((4, 4, channels), 0.5, dtype=np.float32)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("fmt", ["exr-float", "png16", "ktx2-half", "dds-float", "npy"])
def test_nan_and_inf_are_rejected(tmp_path, bad, fmt):
    data = good()
    data[2, 1, 0] = bad
    suffix = {"exr": ".exr", "png16": ".png", "ktx2": ".ktx2", "dds": ".dds", "npy": ".npy"}[fmt.split("-")[0]]
    with pytest.raises(DermisError, match=r"NaN or infinite.*\(2, 1, 0\)"):
        write_texture(tmp_path / f"t{suffix}", data, format=fmt)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "shape, message",
    [
        ((4, 4, 2), "1, 3 or 4 channels"),
        ((4, 5), r"1-D LUT of shape \(n, C\)"),
        ((2, 2, 2, 3), "shape"),
        ((0, 4, 3), "empty"),
        ((0, 3), "empty"),
    ],
)
def test_wrong_shapes(tmp_path, shape, message):
    with pytest.raises(DermisError, match=message):
        write_texture(tmp_path / "t.exr", np.zeros(shape, np.float32))


def test_non_numeric_data(tmp_path):
    with pytest.raises(DermisError, match="real numbers"):
        write_texture(tmp_path / "t.exr", np.array([["a", "b", "c"]]))
    with pytest.raises(DermisError, match="real numbers"):
        write_texture(tmp_path / "t.exr", np.ones((2, 2, 3), dtype=complex))


def test_values_beyond_float32(tmp_path):
    with pytest.raises(DermisError, match="float32 range"):
        write_texture(tmp_path / "t.exr", np.full((1, 1, 3), 1e39))


def test_unknown_format_and_suffix(tmp_path):
    with pytest.raises(DermisError, match="unknown format 'tiff'.*exr-half"):
        write_texture(tmp_path / "t.tiff", good(), format="tiff")
    with pytest.raises(DermisError, match="cannot tell the format.*'.tga'"):
        write_texture(tmp_path / "t.tga", good())
    with pytest.raises(DermisError, match="cannot tell the format"):
        read_texture(tmp_path / "t.bmp")


def test_suffix_must_match_format(tmp_path):
    with pytest.raises(DermisError, match="writes .png files.*rename it to t.png"):
        write_texture(tmp_path / "t.exr", good(), format="png16")


def test_png_range_and_half_range(tmp_path):
    with pytest.raises(DermisError, match=r"\[0, 1\].*spans \[-0.5, -0.5\]"):
        write_texture(tmp_path / "t.png", good() - 1.0)
    with pytest.raises(DermisError, match="65504"):
        write_texture(tmp_path / "t.exr", good() * 2e5, format="exr-half")
    with pytest.raises(DermisError, match="65504"):
        write_texture(tmp_path / "t.ktx2", good() * 2e5, format="ktx2-half")
    write_texture(tmp_path / "t.exr", good() * 2e5, format="exr-float")


def test_srgb_only_for_png(tmp_path):
    for name, fmt in [("t.exr", "exr-half"), ("t.ktx2", "ktx2-float"), ("t.dds", "dds-half"), ("t.npy", "npy")]:
        with pytest.raises(DermisError, match="linear values only"):
            write_texture(tmp_path / name, good(), format=fmt, encoding="srgb")
    with pytest.raises(DermisError, match="'linear' or 'srgb'"):
        write_texture(tmp_path / "t.png", good(), encoding="gamma22")


def test_size_limit_of_gpu_formats(tmp_path):
    wide = np.zeros((1, 16385, 4), np.float32)
    with pytest.raises(DermisError, match="16384"):
        write_texture(tmp_path / "t.ktx2", wide)
    with pytest.raises(DermisError, match="16384"):
        write_texture(tmp_path / "t.dds", wide)


def test_unwritable_paths(tmp_path):
    with pytest.raises(DermisError, match="does not exist"):
        write_texture(tmp_path / "missing" / "t.exr", good())
    (tmp_path / "folder.exr").mkdir()
    with pytest.raises(DermisError, match="cannot write"):
        write_texture(tmp_path / "folder.exr", good())
    assert [p.name for p in tmp_path.iterdir()] == ["folder.exr"]


def test_missing_and_corrupt_files(tmp_path):
    with pytest.raises(DermisError, match="not found"):
        read_texture(tmp_path / "nothing.exr")
    for name in ("t.exr", "t.png", "t.ktx2", "t.dds", "t.npy"):
        (tmp_path / name).write_bytes(b"this is not an image at all, just some bytes" * 10)
        with pytest.raises(DermisError):
            read_texture(tmp_path / name)


def test_truncated_ktx2_and_dds(tmp_path):
    for name in ("t.ktx2", "t.dds"):
        path = write_texture(tmp_path / name, good(4), sidecar=False)
        path.write_bytes(path.read_bytes()[:-10])
        with pytest.raises(DermisError, match="truncated"):
            read_texture(path)


def test_stale_sidecar_is_detected(tmp_path):
    path = write_texture(tmp_path / "t.exr", good())
    write_texture(tmp_path / "other.exr", np.zeros((2, 3, 3)), sidecar=False)
    os.replace(tmp_path / "other.exr", path)
    with pytest.raises(DermisError, match="sidecar is stale"):
        read_texture(path)


def test_rewrite_without_sidecar_cannot_be_misread_through_the_old_one(tmp_path):
    path = write_texture(tmp_path / "t.ktx2", good(3), format="ktx2-float")
    four = np.random.default_rng(0).random((4, 4, 4)).astype(np.float32)
    write_texture(path, four, format="ktx2-float", sidecar=False)
    # The old sidecar says "3 channels expanded to RGBA"; it must not drop the new fourth channel.
    with pytest.raises(DermisError, match="sidecar is stale"):
        read_texture(path)


def test_png_tag_contradicting_sidecar(tmp_path):
    path = write_texture(tmp_path / "t.png", good())
    sidecar = json.loads((tmp_path / "t.png.json").read_text())
    sidecar["encoding"] = "srgb"
    (tmp_path / "t.png.json").write_text(json.dumps(sidecar))
    with pytest.raises(DermisError, match="tagged linear but its sidecar says srgb"):
        read_texture(path)


def test_failure_mid_write_leaves_old_file_and_no_temporary(tmp_path, monkeypatch):
    path = write_texture(tmp_path / "t.exr", good())
    before = path.read_bytes()

    def crash(descriptor):
        raise KeyboardInterrupt("simulated crash during fsync")

    monkeypatch.setattr(atomic.os, "fsync", crash)
    with pytest.raises(KeyboardInterrupt):
        write_texture(path, good() * 2)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.exr", "t.exr.json"]


def test_disk_error_mid_write_becomes_dermis_error(tmp_path, monkeypatch):
    def full(descriptor):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "fsync", full)
    with pytest.raises(DermisError, match="No space left"):
        write_texture(tmp_path / "t.dds", good())
    assert list(tmp_path.iterdir()) == []


def test_bad_metadata_fails_before_any_file_is_written(tmp_path):
    with pytest.raises(DermisError, match="NaN|finite"):
        write_texture(tmp_path / "t.exr", good(), metadata={"scale": float("nan")})
    with pytest.raises(DermisError, match="filled in by dermis"):
        write_texture(tmp_path / "t.exr", good(), metadata={"encoding": "x"})
    with pytest.raises(DermisError, match="JSON cannot hold"):
        write_texture(tmp_path / "t.exr", good(), metadata={"when": object()})
    with pytest.raises(DermisError, match="list of 3 strings"):
        write_texture(tmp_path / "t.exr", good(), metadata={"channels": ["a", "b"]})
    assert list(tmp_path.iterdir()) == []


def test_write_output_errors(tmp_path):
    with pytest.raises(DermisError, match="4096"):
        write_output(tmp_path / "big.glsl", np.zeros((64, 65, 3)), "glsl")
    with pytest.raises(DermisError, match="linear values only"):
        write_output(tmp_path / "t.json", good(), "json", encoding="srgb")
    with pytest.raises(DermisError, match="not shader source|shader source"):
        read_texture(write_output(tmp_path / "t.glsl", good(), "glsl"))
    assert not (tmp_path / "big.glsl").exists()
