"""Generated GLSL/HLSL constants: exact literals, compile with glslangValidator, run on llvmpipe."""

import re
import subprocess

import numpy as np
import pytest

from _tools import own_gl_context, validate_glsl, validate_hlsl
from dermis.errors import DermisError
from dermis.io import (
    glsl_constant,
    glsl_constant_array,
    hlsl_constant,
    hlsl_constant_array,
    read_sidecar,
    write_output,
)
from dermis.io.shader_constants import texture_constants

NUMBER = re.compile(r"-?\d+\.\d*(?:e[+-]\d+)?|-?\d+e[+-]\d+")


def literals(text: str) -> np.ndarray:
    """Every float literal in the text, parsed as float32 (what a compiler does)."""
    return np.array([np.float32(match) for match in NUMBER.findall(text)], dtype=np.float32)


def awkward_values(shape, seed=0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    values = rng.normal(size=shape) * 10.0 ** rng.integers(-8, 8, size=shape)
    values.flat[0] = 0.1
    values.flat[1] = 1.0 / 3.0
    values.flat[2] = 1e-30
    return values


def compile_glsl(tmp_path, body: str, version: str) -> subprocess.CompletedProcess:
    header = "#version 330 core\n" if version == "330" else "#version 300 es\nprecision highp float;\n"
    source = tmp_path / "shader.frag"
    source.write_text(header + body)
    return validate_glsl(source)


def compile_hlsl(tmp_path, body: str) -> subprocess.CompletedProcess:
    source = tmp_path / "shader.hlsl"
    source.write_text(body)
    return validate_hlsl(source)


@pytest.mark.parametrize("type_, width", [("float", 1), ("vec2", 2), ("vec3", 3), ("vec4", 4)])
def test_glsl_array_literals_are_the_float32_values(type_, width):
    values = awkward_values((7, width))
    text = glsl_constant_array("WEIGHTS", values, type_)
    assert text.startswith(f"const {type_} WEIGHTS[7] = {type_}[7](\n")
    np.testing.assert_array_equal(literals(text), values.astype(np.float32).reshape(-1))


def test_hlsl_array_literals_are_the_float32_values():
    values = awkward_values((5, 3), seed=1)
    text = hlsl_constant_array("OFFSETS", values, "float3")
    assert text.startswith("static const float3 OFFSETS[5] = {\n")
    assert text.endswith("};\n")
    np.testing.assert_array_equal(literals(text), values.astype(np.float32).reshape(-1))


def test_scalars_and_vectors():
    assert glsl_constant("STRENGTH", 0.1) == "const float STRENGTH = 0.1;\n"
    assert glsl_constant("ALBEDO", [0.5, 0.25, 1.0], "vec3") == "const vec3 ALBEDO = vec3(0.5, 0.25, 1.0);\n"
    assert glsl_constant("TAPS", 17, "int") == "const int TAPS = 17;\n"
    assert hlsl_constant("ALBEDO", (0.5, 0.25, 1.0), "float3") == (
        "static const float3 ALBEDO = float3(0.5, 0.25, 1.0);\n"
    )
    assert glsl_constant("A", 1.0, comment="mm\nfrom d'Eon 2007") == "// mm\n// from d'Eon 2007\nconst float A = 1.0;\n"


def test_output_is_deterministic():
    values = awkward_values((9, 4))
    assert glsl_constant_array("K", values) == glsl_constant_array("K", values.copy())
    assert hlsl_constant_array("K", values) == hlsl_constant_array("K", values.copy())


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: glsl_constant_array("K", np.zeros((3, 3)), "vec4"), r"shape \(n, 4\)"),
        (lambda: glsl_constant_array("K", np.zeros((0, 4))), r"shape \(n, 4\)"),
        (lambda: glsl_constant_array("K", [[np.nan] * 4]), "NaN"),
        (lambda: glsl_constant("K", np.inf), "NaN or infinity"),
        (lambda: glsl_constant("K", 1.5, "int"), "32-bit integer"),
        (lambda: glsl_constant("K", 1.0, "float4"), "GLSL type 'float4'"),
        (lambda: hlsl_constant("K", 1.0, "vec4"), "HLSL type 'vec4'"),
        (lambda: glsl_constant("2K", 1.0), "not an identifier"),
        (lambda: glsl_constant("gl_K", 1.0), "reserved"),
        (lambda: glsl_constant("A__B", 1.0), "reserved"),
        (lambda: hlsl_constant("float", 1.0), "reserved"),
        (lambda: glsl_constant("K", [1.0, 2.0], "vec3"), "3 value"),
        (lambda: glsl_constant("K", "abc"), "numbers"),
    ],
)
def test_bad_input(call, message):
    with pytest.raises(DermisError, match=message):
        call()


def snippet_set():
    kernel = awkward_values((9, 4), seed=3)
    return (
        glsl_constant("COUNT", 9, "int")
        + glsl_constant("SCALE", 0.001)
        + glsl_constant("TINT", [0.5, 0.25, 0.125], "vec3")
        + glsl_constant_array("KERNEL", kernel, "vec4")
        + glsl_constant_array("WEIGHTS", kernel[:, 0], "float")
        + glsl_constant_array("TAPS", np.arange(9), "int")
    )


@pytest.mark.parametrize("version", ["330", "300es"])
def test_glsl_snippets_compile(tmp_path, version):
    body = snippet_set() + (
        "out vec4 colour;\n"
        "void main() {\n"
        "    vec4 sum = vec4(0.0);\n"
        "    for (int i = 0; i < COUNT; ++i) sum += KERNEL[i] * WEIGHTS[i] * float(TAPS[i]);\n"
        "    colour = sum * SCALE + vec4(TINT, 1.0);\n"
        "}\n"
    )
    result = compile_glsl(tmp_path, body, version)
    assert result.returncode == 0, result.stdout + result.stderr


def test_hlsl_snippets_compile(tmp_path):
    kernel = awkward_values((9, 4), seed=3)
    body = (
        hlsl_constant("COUNT", 9, "int")
        + hlsl_constant("TINT", [0.5, 0.25, 0.125], "float3")
        + hlsl_constant_array("KERNEL", kernel, "float4")
        + hlsl_constant_array("WEIGHTS", kernel[:, 0], "float")
        + "float4 main() : SV_Target {\n"
        "    float4 sum = 0;\n"
        "    for (int i = 0; i < COUNT; ++i) sum += KERNEL[i] * WEIGHTS[i];\n"
        "    return sum + float4(TINT, 1.0);\n"
        "}\n"
    )
    result = compile_hlsl(tmp_path, body)
    assert result.returncode == 0, result.stdout + result.stderr


def test_a_typo_does_fail_to_compile(tmp_path):
    """The compile tests can fail: a broken snippet is reported as an error."""
    broken = glsl_constant_array("K", np.ones((2, 4))).replace("vec4[2]", "vec4[3]")
    result = compile_glsl(tmp_path, broken + "out vec4 c;\nvoid main() { c = K[0]; }\n", "330")
    assert result.returncode != 0


@pytest.mark.parametrize("channels", [1, 3, 4])
def test_texture_outputs_compile_and_hold_the_texels(tmp_path, channels):
    lut = np.random.default_rng(channels).random((2, 8, channels))
    glsl = write_output(tmp_path / "skin-lut.glsl", lut, "glsl", {"texture": "test LUT"})
    hlsl = write_output(tmp_path / "skin-lut.hlsl", lut, "hlsl")
    glsl_text, hlsl_text = glsl.read_text(), hlsl.read_text()
    assert "const int SKIN_LUT_WIDTH = 8;" in glsl_text and "const int SKIN_LUT_HEIGHT = 2;" in glsl_text
    access = "SKIN_LUT[1 * SKIN_LUT_WIDTH + 3]"
    swizzle = {1: "vec4({0})", 3: "vec4({0}, 1.0)", 4: "{0}"}[channels].format(access)
    result = compile_glsl(tmp_path, glsl_text + f"out vec4 c;\nvoid main() {{ c = {swizzle}; }}\n", "300es")
    assert result.returncode == 0, result.stdout
    hlsl_swizzle = {1: "float4({0}, 0, 0, 1)", 3: "float4({0}, 1.0)", 4: "{0}"}[channels].format(access)
    result = compile_hlsl(tmp_path, hlsl_text + f"float4 main() : SV_Target {{ return {hlsl_swizzle}; }}\n")
    assert result.returncode == 0, result.stdout
    values = literals(glsl_text.split("] = ")[1])
    np.testing.assert_array_equal(values, lut.astype(np.float32).reshape(-1))
    sidecar = read_sidecar(glsl)
    assert sidecar["format"]["constant"] == "SKIN_LUT"
    assert sidecar["shape"] == {"height": 2, "width": 8, "channels": channels}


def test_texture_constants_limit():
    texture_constants("K", np.zeros((64, 64, 3), np.float32), "glsl")
    with pytest.raises(DermisError, match="4097 texels"):
        texture_constants("K", np.zeros((1, 4097, 3), np.float32), "glsl")


def test_gpu_reads_back_exactly_the_float32_values():
    """Render the constants on Mesa llvmpipe and read the float32 framebuffer back."""
    import moderngl

    context = own_gl_context()
    values = awkward_values((16, 4), seed=7)
    try:
        program = context.program(
            vertex_shader=(
                "#version 330 core\n"
                "void main() {\n"
                "    vec2 corner = vec2(float(gl_VertexID % 2), float(gl_VertexID / 2));\n"
                "    gl_Position = vec4(corner * 4.0 - 1.0, 0.0, 1.0);\n"
                "}\n"
            ),
            fragment_shader=(
                "#version 330 core\n" + glsl_constant_array("VALUES", values, "vec4") + "out vec4 colour;\n"
                "void main() { colour = VALUES[int(gl_FragCoord.x)]; }\n"
            ),
        )
        target = context.framebuffer([context.renderbuffer((16, 1), components=4, dtype="f4")])
        target.use()
        context.vertex_array(program, []).render(moderngl.TRIANGLES, vertices=3)
        pixels = np.frombuffer(target.read(components=4, dtype="f4"), dtype=np.float32).reshape(16, 4)
    finally:
        context.release()
    np.testing.assert_array_equal(pixels, values.astype(np.float32))


@pytest.mark.parametrize("stem", ["-", "é", "_", "...", "2x", "penner-lut"])
def test_every_file_stem_gives_a_usable_constant_name(tmp_path, stem):
    """A stem without ASCII letters or digits (-o -.glsl, -o é.glsl) still writes: the name and its
    _WIDTH / _HEIGHT companions are identifiers that are not reserved."""
    path = tmp_path / f"{stem}.glsl"
    write_output(path, np.zeros((1, 3, 4), np.float32), format="glsl")
    names = re.findall(r"const int (\w+)_WIDTH", path.read_text())
    assert len(names) == 1 and re.fullmatch(r"[A-Z][A-Z0-9]*(_[A-Z0-9]+)*", names[0])
