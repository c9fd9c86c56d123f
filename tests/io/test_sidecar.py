"""The JSON sidecar: content, determinism, axes and metadata handling."""

import json

import numpy as np
import pytest

import dermis
from _tools import own_gl_context
from dermis.errors import DermisError
from dermis.io import (
    read_sidecar,
    read_texture,
    sidecar_path,
    texture_axis,
    write_output,
    write_texture,
)


def lut(height=4, width=8, channels=3):
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    grid = np.stack(np.meshgrid(u, v), axis=-1)  # (H, W, 2)
    columns = [grid, grid[..., :1] * grid[..., 1:], np.full_like(grid[..., :1], 0.25)]
    return np.concatenate(columns, axis=-1)[..., :channels].astype(np.float32)


def test_sidecar_sits_next_to_the_texture(tmp_path):
    path = write_texture(tmp_path / "lut.exr", lut())
    assert sidecar_path(path) == tmp_path / "lut.exr.json"
    assert (tmp_path / "lut.exr.json").is_file()


def test_sidecar_describes_the_texture(tmp_path):
    profile = dermis.profile("dEon2007")
    axes = [
        texture_axis("cos_theta", "1", -1.0, 1.0, 8, along="u"),
        texture_axis("curvature", "1/mm", 0.0, 1.0, 4, along="v"),
    ]
    path = write_texture(
        tmp_path / "lut.png",
        lut(),
        format="png16",
        encoding="srgb",
        metadata={"profile": profile, "texture": "pre-integrated diffuse LUT", "axes": axes},
    )
    sidecar = read_sidecar(path)
    assert sidecar["dermis_version"] == dermis.__version__
    assert sidecar["file"] == "lut.png"
    assert sidecar["profile"] == json.loads(json.dumps(profile.to_dict()))
    assert sidecar["texture"] == "pre-integrated diffuse LUT"
    assert sidecar["encoding"] == "srgb" and "IEC 61966-2-1" in sidecar["encoding_description"]
    assert sidecar["shape"] == {"height": 4, "width": 8, "channels": 3}
    assert sidecar["channels"] == ["R", "G", "B"]
    assert sidecar["format"]["name"] == "png16" and sidecar["format"]["bit_depth"] == 16
    assert "(col + 0.5) / width" in sidecar["texel_mapping"]
    # Value range of lut(): u and v run over texel centres (0.5/n .. 1 - 0.5/n), product in between.
    assert sidecar["value_range"]["min"] == [pytest.approx(1 / 16), pytest.approx(1 / 8), pytest.approx(1 / 128)]
    assert sidecar["value_range"]["max"] == [pytest.approx(15 / 16), pytest.approx(7 / 8), pytest.approx(105 / 128)]
    assert sidecar["axes"][1]["unit"] == "1/mm"
    assert sidecar["axes"][0]["first_texel_centre"] == -1.0


def test_rgba_formats_say_how_they_expanded(tmp_path):
    for channels, note in [(1, "copied to R, G and B"), (3, "A = 1"), (4, None)]:
        path = write_texture(tmp_path / f"t{channels}.dds", lut(channels=channels), format="dds-float")
        sidecar = read_sidecar(path)
        assert sidecar["format"]["channels_in_file"] == ["R", "G", "B", "A"]
        expansion = sidecar["format"]["expanded_to_rgba"]
        assert (expansion is None) if note is None else (note in expansion)
        assert sidecar["format"]["dxgi_format"] == 2
        assert read_texture(path).shape[2] == channels


def test_ktx2_sidecar_names_the_vulkan_format(tmp_path):
    sidecar = read_sidecar(write_texture(tmp_path / "t.ktx2", lut(), format="ktx2-half"))
    assert sidecar["format"]["vk_format"] == 97
    assert sidecar["format"]["vk_format_name"] == "VK_FORMAT_R16G16B16A16_SFLOAT"
    assert sidecar["format"]["key_value"]["KTXorientation"] == "rd"


def test_text_is_sorted_and_has_no_clock(tmp_path):
    path = write_texture(tmp_path / "t.exr", lut(), metadata={"b": 1, "a": {"z": 2, "y": [1, 2]}})
    text = sidecar_path(path).read_text()
    assert text == json.dumps(json.loads(text), indent=2, sort_keys=True, ensure_ascii=False) + "\n"
    assert not any(word in text.lower() for word in ("date", "time", "created"))


def test_numpy_values_in_metadata(tmp_path):
    metadata = {"weights": np.array([0.25, 0.5]), "count": np.int64(3), "scale": np.float32(0.1)}
    sidecar = read_sidecar(write_texture(tmp_path / "t.exr", lut(), metadata=metadata))
    assert sidecar["weights"] == [0.25, 0.5] and sidecar["count"] == 3
    assert np.float32(sidecar["scale"]) == np.float32(0.1)


def test_channel_meaning_can_be_given(tmp_path):
    meaning = ["diffuse_r", "diffuse_g", "diffuse_b"]
    sidecar = read_sidecar(write_texture(tmp_path / "t.exr", lut(), metadata={"channels": meaning}))
    assert sidecar["channels"] == meaning


def test_texture_axis_validation():
    axis = texture_axis("r", "mm", 0.0, 2.0, 3, along="v")
    assert axis["mapping"].startswith("r = first + (last - first) * i / (size - 1)")
    assert "v = (i + 0.5) / height" in axis["mapping"]
    custom = texture_axis("theta", "rad", 0.0, 3.14, 5, along="u", spacing="acos", mapping="theta = acos(2u - 1)")
    assert custom["mapping"] == "theta = acos(2u - 1)"
    with pytest.raises(DermisError, match="along"):
        texture_axis("r", "mm", 0, 1, 3, along="x")
    with pytest.raises(DermisError, match="positive integer"):
        texture_axis("r", "mm", 0, 1, 0, along="u")
    with pytest.raises(DermisError, match="mapping"):
        texture_axis("r", "mm", 0, 1, 3, along="u", spacing="log")
    with pytest.raises(DermisError, match="finite"):
        texture_axis("r", "mm", 0, float("inf"), 3, along="u")


def test_json_table_holds_the_sidecar_and_exact_numbers(tmp_path):
    data = np.random.default_rng(4).normal(size=(3, 5, 4)).astype(np.float32)
    path = write_output(tmp_path / "lut.json", data, "json", {"texture": "kernel"})
    table = json.loads(path.read_text())
    assert table["texture"] == "kernel" and table["format"]["name"] == "json"
    np.testing.assert_array_equal(np.float32(table["data"]), data)
    np.testing.assert_array_equal(read_texture(path), data)
    assert not sidecar_path(path).exists()  # the description is inside the file


def test_malformed_sidecar(tmp_path):
    path = write_texture(tmp_path / "t.exr", lut())
    sidecar_path(path).write_text("[1, 2")
    with pytest.raises(DermisError, match="malformed sidecar"):
        read_texture(path)


def test_sidecar_records_the_file_hash(tmp_path):
    import hashlib

    for name in ("t.exr", "t.png", "t.ktx2", "t.dds", "t.npy"):
        path = write_texture(tmp_path / name, lut())
        assert read_sidecar(path)["file_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    glsl = write_output(tmp_path / "t.glsl", lut(), "glsl")
    assert read_sidecar(glsl)["file_sha256"] == hashlib.sha256(glsl.read_bytes()).hexdigest()


def test_texel_mapping_statement_holds_in_opengl(tmp_path):
    """Upload a written texture's rows in stored order and sample at the documented centres."""
    import moderngl

    context = own_gl_context()
    height, width = 3, 5
    data = np.random.default_rng(8).random((height, width, 4)).astype(np.float32)
    raw = write_texture(tmp_path / "t.dds", data, format="dds-float").read_bytes()
    stored = raw[148:]  # texels after the DX10 DDS header, rows in file order
    try:
        texture = context.texture((width, height), 4, stored, dtype="f4")
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        program = context.program(
            vertex_shader=(
                "#version 330 core\n"
                "void main() {\n"
                "    vec2 corner = vec2(float(gl_VertexID % 2), float(gl_VertexID / 2));\n"
                "    gl_Position = vec4(corner * 4.0 - 1.0, 0.0, 1.0);\n"
                "}\n"
            ),
            fragment_shader=(
                "#version 330 core\n"
                "uniform sampler2D lut;\n"
                "uniform vec2 size;\n"
                "out vec4 colour;\n"
                "void main() {\n"
                "    ivec2 texel = ivec2(gl_FragCoord.xy);\n"
                "    vec2 uv = (vec2(texel) + 0.5) / size;\n"  # the sidecar's centre formula
                "    colour = texture(lut, uv);\n"
                "}\n"
            ),
        )
        program["size"].value = (float(width), float(height))
        target = context.framebuffer([context.renderbuffer((width, height), components=4, dtype="f4")])
        target.use()
        texture.use(0)
        context.vertex_array(program, []).render(moderngl.TRIANGLES, vertices=3)
        pixels = np.frombuffer(target.read(components=4, dtype="f4"), dtype=np.float32)
    finally:
        context.release()
    # Framebuffer row j (from the bottom, gl_FragCoord.y = j + 0.5) sampled v = (j + 0.5) / H,
    # which the sidecar says is texel row j of the file.
    np.testing.assert_array_equal(pixels.reshape(height, width, 4), data)
