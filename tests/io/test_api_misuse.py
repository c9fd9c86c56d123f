"""Misusing the io API raises DermisError saying what to pass instead, and writes nothing."""

import numpy as np
import pytest

from dermis.errors import DermisError
from dermis.io import read_sidecar, read_texture, sidecar_path, texture_axis, write_output, write_texture
from dermis.io.manifest import verify

GOOD = np.full((2, 2, 3), 0.5, np.float32)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda d: write_texture(None, GOOD), "path must be a file name .* not NoneType"),
        (lambda d: write_texture(3, GOOD), "not int"),
        (lambda d: write_texture(b"t.exr", GOOD), "not bytes; decode it first"),
        (lambda d: write_texture("", GOOD), "empty; give a file name"),
        (lambda d: write_texture(d / "t\0.exr", GOOD), "NUL character"),
        (lambda d: write_texture(d / "t.exr", None), "texture data is None"),
        (lambda d: write_texture(d / "t.exr", GOOD.astype(complex)), r"not complex .*numpy.real"),
        (lambda d: write_texture(d / "t.exr", [[1 + 2j, 0, 0]]), "not complex"),
        (lambda d: write_texture(d / "t.exr", np.ones((2, 2, 3), bool)), "real numbers, not dtype bool"),
        (lambda d: write_texture(d / "t.exr", "abc"), "real numbers"),
        (lambda d: write_texture(d / "t.exr", [[1, 2, 3], [1, 2]]), "not an array of numbers"),
        (lambda d: write_texture(d / "t.exr", GOOD, format=3), "format must be a format name"),
        (lambda d: write_texture(d / "t.png", GOOD, encoding=None), "encoding must be 'linear' or 'srgb'"),
        (lambda d: write_texture(d / "t.exr", GOOD, metadata=[1]), "metadata must be a dict"),
        (lambda d: write_texture(d / "t.exr", GOOD, sidecar="no"), "sidecar must be True or False"),
        (lambda d: write_output(None, GOOD), "not NoneType"),
        (lambda d: write_output(d / "t.exr", GOOD, ["exr"]), "format must be a format name"),
        (lambda d: read_texture(None), "texture path must be a file name"),
        (lambda d: read_sidecar(5), "texture path must be a file name"),
        (lambda d: sidecar_path(None), "texture path must be a file name"),
        (lambda d: verify(None), "must be a file name"),
        (lambda d: texture_axis("x", "mm", "0", 1, 4, along="u"), "first and last must be numbers"),
    ],
)
def test_misuse_is_a_dermis_error_and_writes_nothing(tmp_path, call, message):
    with pytest.raises(DermisError, match=message):
        call(tmp_path)
    assert list(tmp_path.iterdir()) == []
