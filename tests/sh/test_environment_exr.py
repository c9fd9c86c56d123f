"""OpenEXR environments: read through dermis.io's decoder, projected like any equirect."""

import numpy as np
import pytest

from dermis.errors import DermisError
from dermis.io import write_texture
from dermis.sh import sh_project
from dermis.sh.environment import read_environment


def test_exr_environment_round_trips_and_projects_a_constant_sky(tmp_path):
    sky = np.full((32, 64, 3), (0.5, 1.0, 2.0), dtype=np.float32)
    path = write_texture(tmp_path / "sky.exr", sky, format="exr-float")
    assert np.array_equal(read_environment(path), sky)
    # Band-limited weights integrate a constant exactly (exact solid angles alone leave an
    # O(1/H^2) residue in the bands whose basis varies across a texel row).
    coefficients = sh_project(path, quadrature="band-limited")
    # A constant radiance c has only the band-0 coefficient, c * sqrt(4 pi).
    assert np.allclose(coefficients[0], np.sqrt(4.0 * np.pi) * sky[0, 0], rtol=1e-6)
    assert np.allclose(coefficients[1:], 0.0, atol=1e-6)


def test_single_channel_exr_is_grey(tmp_path):
    grey = np.linspace(0.0, 1.0, 8 * 16, dtype=np.float32).reshape(8, 16, 1)
    path = write_texture(tmp_path / "grey.exr", grey, format="exr-float")
    image = read_environment(path)
    assert image.shape == (8, 16, 3)
    assert np.array_equal(image[..., 0], grey[..., 0]) and np.array_equal(image[..., 2], grey[..., 0])


def test_missing_or_broken_exr_is_a_clear_error(tmp_path):
    with pytest.raises(DermisError, match="not found"):
        read_environment(tmp_path / "none.exr")
    broken = tmp_path / "broken.exr"
    broken.write_bytes(b"not an exr at all")
    with pytest.raises(DermisError):
        read_environment(broken)
