"""common_sh.glsl / common_sh.hlsl: they compile, their constants are dermis's, and the GLSL computes
what dermis.sh computes (run on the EGL software rasteriser)."""

import re
from pathlib import Path

import numpy as np
import pytest

import dermis.sh.basis as basis
from _tools import validate_glsl, validate_hlsl
from dermis.bake.zh import bake_zh, lut_curvatures, zh_lookup
from dermis.sh import DATA_LAMBERT_ZH, sh_irradiance, sh_irradiance_zonal

SHADERS = Path(__import__("dermis").__file__).parent / "shaders"
GLSL = (SHADERS / "common_sh.glsl").read_text()
HLSL = (SHADERS / "hlsl" / "common_sh.hlsl").read_text()

FRAGMENT_MAIN = """
uniform vec3 u_sh[9];
uniform sampler2D u_lut;
uniform sampler2D u_normals;
uniform float u_kappa_max;
uniform int u_mode;
out vec4 o_colour;
void main() {
    vec4 texel = texelFetch(u_normals, ivec2(gl_FragCoord.xy), 0);
    vec3 n = normalize(texel.xyz);
    vec3 e;
    if (u_mode == 0) {
        e = sh_irradiance_lambert(n, u_sh);
    } else {
        vec3 zh0, zh1, zh2;
        sh_skin_zh_fetch(u_lut, texel.w, u_kappa_max, zh0, zh1, zh2);
        e = sh_irradiance_skin_zh(n, u_sh, zh0, zh1, zh2);
    }
    o_colour = vec4(e, 1.0);
}
"""


def _constants(text):
    return {name: float(value) for name, value in re.findall(r"const float (\w+) = ([-0-9.e]+);", text)}


@pytest.mark.parametrize("text", [GLSL, HLSL], ids=["glsl", "hlsl"])
def test_shader_constants_are_the_python_ones(text):
    c = _constants(text)
    assert c["DERMIS_SH_Y00"] == basis.CONSTANT_SH_Y00
    assert c["DERMIS_SH_Y1"] == basis.CONSTANT_SH_Y1
    assert c["DERMIS_SH_Y2_XY"] == basis.CONSTANT_SH_Y2_XY
    assert c["DERMIS_SH_Y20"] == basis.CONSTANT_SH_Y20
    assert c["DERMIS_SH_Y22"] == basis.CONSTANT_SH_Y22
    assert [c[f"DERMIS_ZH_ROTATION_{l}"] for l in range(3)] == basis.DATA_ZH_ROTATION.tolist()
    assert [c[f"DERMIS_LAMBERT_ZH_{l}"] for l in range(3)] == DATA_LAMBERT_ZH.tolist()


@pytest.mark.parametrize("version", ["330 core", "300 es"])
def test_glsl_compiles(tmp_path, version):
    source = f"#version {version}\n" + ("precision highp float;\n" if "es" in version else "") + GLSL + FRAGMENT_MAIN
    (tmp_path / "probe.frag").write_text(source)
    result = validate_glsl(tmp_path / "probe.frag")
    assert result.returncode == 0, result.stdout + result.stderr


def test_hlsl_compiles(tmp_path):
    main = """
float3 u_sh[9];
Texture2D u_lut;
SamplerState u_sampler;
float u_kappa;
float4 main(float3 n : NORMAL) : SV_Target {
    float3 zh0, zh1, zh2;
    sh_skin_zh_fetch(u_lut, u_sampler, u_kappa, 0.5, zh0, zh1, zh2);
    return float4(sh_irradiance_lambert(n, u_sh) + sh_irradiance_skin_zh(n, u_sh, zh0, zh1, zh2), 1.0);
}
"""
    (tmp_path / "probe.hlsl").write_text(HLSL + main)
    result = validate_hlsl(tmp_path / "probe.hlsl")
    assert result.returncode == 0, result.stdout + result.stderr


def _render(sh, normals, curvature, lut_image, kappa_max, mode):
    import moderngl

    from dermis.render.context import gl_context

    ctx = gl_context()
    vertex = (
        "#version 330 core\n"
        "void main() { vec2 p = vec2((gl_VertexID & 1) * 4 - 1, (gl_VertexID & 2) * 2 - 1); "
        "gl_Position = vec4(p, 0.0, 1.0); }"
    )
    program = ctx.program(vertex_shader=vertex, fragment_shader="#version 330 core\n" + GLSL + FRAGMENT_MAIN)
    count = len(normals)
    data = np.concatenate([normals, curvature[:, None]], axis=1).astype("f4")
    normal_texture = ctx.texture((count, 1), 4, data.tobytes(), dtype="f4")
    normal_texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
    lut = ctx.texture((lut_image.shape[1], 3), 3, np.ascontiguousarray(lut_image, dtype="f4").tobytes(), dtype="f4")
    lut.filter = (moderngl.LINEAR, moderngl.LINEAR)
    lut.repeat_x = lut.repeat_y = False
    target = ctx.texture((count, 1), 4, dtype="f4")
    framebuffer = ctx.framebuffer(color_attachments=[target])
    framebuffer.use()
    ctx.viewport = (0, 0, count, 1)
    normal_texture.use(0)
    lut.use(1)
    program["u_normals"] = 0
    program["u_lut"] = 1
    program["u_sh"].write(np.asarray(sh, dtype="f4").tobytes())
    program["u_kappa_max"] = kappa_max
    program["u_mode"] = mode
    ctx.vertex_array(program, []).render(moderngl.TRIANGLES, vertices=3)
    out = np.frombuffer(framebuffer.read(components=4, dtype="f4"), dtype="f4").reshape(count, 4)[:, :3]
    for resource in (framebuffer, target, lut, normal_texture, program):
        resource.release()
    return out


def test_glsl_computes_what_python_computes():
    rng = np.random.default_rng(9)
    sh = rng.normal(size=(9, 3))
    normals = rng.normal(size=(64, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    kappa_max = 0.5
    lut = bake_zh("dEon2007", 16, kappa_max)
    curvature = np.concatenate([lut_curvatures(16, kappa_max), rng.uniform(0, 0.6, 48)])
    image = lut / DATA_LAMBERT_ZH[:, None, None]
    lambert = _render(sh, normals, curvature, image, kappa_max, mode=0)
    np.testing.assert_allclose(lambert, sh_irradiance(sh, normals), atol=2e-5)
    skin = _render(sh, normals, curvature, image, kappa_max, mode=1)
    zh = zh_lookup(lut, curvature, kappa_max)
    expected = sh_irradiance_zonal(sh, normals, zh)
    # GPU linear filtering weights have 8 fractional bits: allow for that between texel centres
    np.testing.assert_allclose(skin, expected, atol=3e-3)
    np.testing.assert_allclose(skin[:16], expected[:16], atol=2e-5)
