"""write_texture / read_texture round trips for every format and channel count.

Expected values are computed here from first principles (IEEE half rounding by NumPy's float16
cast, PNG quantisation round(v * 65535), the IEC sRGB formula), not by the code under test.
"""

import numpy as np
import pytest

from dermis.io import read_sidecar, read_texture, write_texture

CHANNELS = (1, 3, 4)
EXTENSIONS = {"exr": ".exr", "png16": ".png", "png8": ".png", "ktx2": ".ktx2", "dds": ".dds", "npy": ".npy"}
FLOAT_FORMATS = ("exr-float", "ktx2-float", "dds-float", "npy")
HALF_FORMATS = ("exr-half", "ktx2-half", "dds-half")


def sample(channels: int, *, low=-3.0, high=3.0, shape=(5, 7), seed=0) -> np.ndarray:
    rng = np.random.default_rng(seed + channels)
    return rng.uniform(low, high, size=(*shape, channels)).astype(np.float32)


def path_for(folder, fmt: str):
    return folder / f"texture{EXTENSIONS[fmt.split('-')[0]]}"


def iec_encode(value):
    value = np.asarray(value, dtype=np.float64)
    return np.where(value <= 0.0031308, 12.92 * value, 1.055 * np.abs(value) ** (1 / 2.4) - 0.055)


@pytest.mark.parametrize("channels", CHANNELS)
@pytest.mark.parametrize("fmt", FLOAT_FORMATS)
def test_float_formats_are_exact(tmp_path, fmt, channels):
    data = sample(channels)
    path = write_texture(path_for(tmp_path, fmt), data, format=fmt)
    back = read_texture(path)
    assert back.dtype == np.float32
    assert back.shape == data.shape
    np.testing.assert_array_equal(back, data)


@pytest.mark.parametrize("channels", CHANNELS)
@pytest.mark.parametrize("fmt", HALF_FORMATS)
def test_half_formats_round_to_nearest_half(tmp_path, fmt, channels):
    data = sample(channels)
    path = write_texture(path_for(tmp_path, fmt), data, format=fmt)
    back = read_texture(path)
    assert back.shape == data.shape
    # Exactly IEEE round-to-nearest-even to binary16, and so within half an ulp: 2^-11 relative.
    np.testing.assert_array_equal(back, data.astype(np.float16).astype(np.float32))
    assert np.all(np.abs(back - data) <= np.abs(data) * 2.0**-11 + 2.0**-25)


@pytest.mark.parametrize("channels", CHANNELS)
@pytest.mark.parametrize("fmt, bits", [("png16", 16), ("png8", 8)])
def test_linear_png_quantisation_error(tmp_path, fmt, bits, channels):
    data = sample(channels, low=0.0, high=1.0, shape=(9, 11))
    data[0, 0] = 0.0
    data[0, 1] = 1.0
    back = read_texture(write_texture(tmp_path / "t.png", data, format=fmt))
    assert back.shape == data.shape
    step = (1 << bits) - 1
    assert np.max(np.abs(back.astype(np.float64) - data)) <= 0.5 / step + 1e-7
    np.testing.assert_array_equal(back[0, 0], 0.0)
    np.testing.assert_array_equal(back[0, 1], 1.0)


@pytest.mark.parametrize("channels", CHANNELS)
def test_srgb_png16_error_is_half_a_step_in_the_encoded_domain(tmp_path, channels):
    data = sample(channels, low=0.0, high=1.0, shape=(9, 11))
    back = read_texture(write_texture(tmp_path / "t.png", data, format="png16", encoding="srgb"))
    colour = slice(0, 3) if channels == 4 else slice(0, channels)
    error = np.abs(iec_encode(back[..., colour]) - iec_encode(data[..., colour]))
    assert error.max() <= 0.5 / 65535 + 1e-6
    if channels == 4:  # alpha is stored linearly
        assert np.max(np.abs(back[..., 3] - data[..., 3])) <= 0.5 / 65535 + 1e-7


@pytest.mark.parametrize(
    "fmt", ["exr-half", "exr-float", "png16", "png8", "ktx2-half", "ktx2-float", "dds-half", "dds-float", "npy"]
)
@pytest.mark.parametrize("shape", [(16, 3), (16, 4), (16, 1), (16,)])
def test_one_dimensional_luts_become_height_one(tmp_path, fmt, shape):
    data = np.linspace(0.0, 1.0, int(np.prod(shape)), dtype=np.float32).reshape(shape)
    back = read_texture(write_texture(path_for(tmp_path, fmt), data, format=fmt))
    channels = shape[1] if len(shape) == 2 else 1
    assert back.shape == (1, 16, channels)
    np.testing.assert_allclose(back.reshape(shape), data, atol=0.5 / 255 + 1e-7)


def test_suffix_picks_the_default_format(tmp_path):
    data = sample(3)
    expected = {".exr": "exr-float", ".png": "png16", ".ktx2": "ktx2-half", ".dds": "dds-half", ".npy": "npy"}
    for suffix, name in expected.items():
        path = write_texture(tmp_path / f"t{suffix}", np.clip(data, 0, 1))
        assert read_sidecar(path)["format"]["name"] == name


def test_path_without_suffix_gets_the_format_extension(tmp_path):
    path = write_texture(tmp_path / "lut", sample(3), format="ktx2")
    assert path == tmp_path / "lut.ktx2"
    assert path.is_file() and (tmp_path / "lut.ktx2.json").is_file()


def test_integer_input_is_converted(tmp_path):
    data = np.arange(12).reshape(2, 2, 3)
    back = read_texture(write_texture(tmp_path / "t.exr", data))
    np.testing.assert_array_equal(back, data.astype(np.float32))


def test_sidecar_can_be_omitted(tmp_path):
    path = write_texture(tmp_path / "t.exr", sample(3), sidecar=False)
    assert not (tmp_path / "t.exr.json").exists()
    assert read_texture(path).shape == (5, 7, 3)


def test_ktx2_and_dds_without_sidecar_read_back_as_rgba(tmp_path):
    data = sample(3)
    for fmt in ("ktx2-float", "dds-float"):
        path = write_texture(path_for(tmp_path, fmt), data, format=fmt, sidecar=False)
        back = read_texture(path)
        assert back.shape == (5, 7, 4)
        np.testing.assert_array_equal(back[..., :3], data)
        np.testing.assert_array_equal(back[..., 3], 1.0)


def test_single_channel_is_replicated_to_grey_in_rgba_formats(tmp_path):
    data = sample(1)
    path = write_texture(tmp_path / "t.dds", data, format="dds-float", sidecar=False)
    back = read_texture(path)
    for channel in range(3):
        np.testing.assert_array_equal(back[..., channel], data[..., 0])
    np.testing.assert_array_equal(back[..., 3], 1.0)


@pytest.mark.parametrize(
    "fmt", ["exr-half", "exr-float", "png16", "png8", "ktx2-half", "ktx2-float", "dds-half", "dds-float", "npy"]
)
def test_identical_input_gives_identical_bytes(tmp_path, fmt):
    data = sample(3, low=0.0, high=1.0)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first = write_texture(path_for(tmp_path / "a", fmt), data, format=fmt, metadata={"texture": "t"})
    second = write_texture(path_for(tmp_path / "b", fmt), data.copy(), format=fmt, metadata={"texture": "t"})
    assert first.read_bytes() == second.read_bytes()
    assert (first.parent / (first.name + ".json")).read_bytes() == (
        second.parent / (second.name + ".json")
    ).read_bytes()
