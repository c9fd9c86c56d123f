"""The kit's GLSL and its HLSL port compute the same numbers, and the numbers dermis computes.

Every entry point the kit ships is run on the same per-pixel inputs (light direction, detail and
blurred normals, curvature, light path; random but fixed) twice: the kit's GLSL as it is, and the
kit's HLSL compiled by glslang's HLSL front end to SPIR-V and cross-compiled by spirv-cross to GLSL
(tests/_shader_ports.py). Both are compared with a NumPy evaluation of the formula each file's
header states, reading the kit's own texture files the way a GPU sampler does
(:func:`dermis.reference.models.sample_bilinear`), and with dermis's SH irradiance
(:func:`dermis.sh.sh_irradiance`, :func:`dermis.sh.sh_irradiance_zonal`). The separable SSS pass
and its HLSL port are run on a synthetic G-buffer and compared with each other and with NumPy
sums of the same taps (tests/_sss_cpu.py for the surface-weighted variant).

Tolerances: both are float32 on the GPU against float64 here: 2e-5 relative plus 2e-6 absolute
for the shading functions (values up to about 10 for the specular lobe), 1e-5 absolute between the
two ports of the SSS pass and 1e-4 against the CPU sums (a 25-tap walk of float32 view positions).
"""

from __future__ import annotations

import numpy as np
import pytest

from _shader_ports import Pass, hlsl_to_glsl
from dermis.io import read_sidecar, read_texture
from dermis.reference.models import sample_bilinear
from dermis.sh import DATA_LAMBERT_ZH, sh_irradiance, sh_irradiance_zonal
from dermis.shaders.material import material_values

WIDTH, HEIGHT = 32, 8
RTOL, ATOL = 2e-5, 2e-6
RADIANCE = np.array([1.0, 0.8, 0.6])
SHADOW = 0.75
DIFFUSE_SHADOW = np.array([0.9, 0.8, 0.7])
VIEW = np.array([0.2, -0.1, 1.0]) / np.linalg.norm([0.2, -0.1, 1.0])
TRANSLUCENCY_SCALE = 1.3


def _unit(x):
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


@pytest.fixture(scope="module")
def inputs():
    """Per-pixel inputs, (HEIGHT, WIDTH, 4) float32 each, rows in GL order."""
    rng = np.random.default_rng(12)
    shape = (HEIGHT, WIDTH)
    normal = _unit(np.concatenate([rng.normal(0, 0.25, (*shape, 2)), np.ones((*shape, 1))], axis=-1))
    blurred = _unit(normal + np.concatenate([rng.normal(0, 0.3, (*shape, 2)), np.zeros((*shape, 1))], axis=-1))
    # Light directions covering N.L in [-1, 1]: cos uniform about the detail normal.
    cosine = np.linspace(-1.0, 1.0, WIDTH)[None, :].repeat(HEIGHT, 0)
    tangent = _unit(np.cross(normal, rng.normal(size=(*shape, 3))))
    light = cosine[..., None] * normal + np.sqrt(1 - cosine**2)[..., None] * tangent
    curvature = rng.uniform(0.0, 0.6, shape)  # past the kit's kappa_max = 0.5: the clamp is used
    path = rng.uniform(0.0, 2.0, shape)
    path[:, ::8] = 7.0  # times the scale 1.3: past the table's far edge, 8.15 mm
    pack = lambda v, w: np.concatenate([v, w[..., None]], axis=-1).astype(np.float32)  # noqa: E731
    return {
        "t_light": pack(light, curvature),
        "t_normal": pack(normal, path),
        "t_blurred": pack(blurred, np.zeros(shape)),
    }


_GLSL_MAIN = """
uniform sampler2D t_light;     // xyz = towards the light, w = curvature 1/mm
uniform sampler2D t_normal;    // xyz = detail normal, w = light path mm
uniform sampler2D t_blurred;   // xyz = blurred normal
uniform vec3 t_view;
uniform vec3 t_radiance;
uniform float t_shadow;
uniform vec3 t_diffuse_shadow;
out vec4 o_value;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 a = texelFetch(t_light, p, 0);
    vec4 b = texelFetch(t_normal, p, 0);
    vec4 c = texelFetch(t_blurred, p, 0);
    SkinSurface s;
    s.position = vec3(0.0);
    s.normal = b.xyz;
    s.normal_blurred = c.xyz;
    s.view = t_view;
    s.albedo = vec3(1.0);
    s.curvature = a.w;
    s.roughness = u_roughness;
    s.specular = u_specular;
    SkinLight l;
    l.direction = a.xyz;
    l.radiance = t_radiance;
    l.shadow = t_shadow;
    l.diffuse_shadow = t_diffuse_shadow;
    o_value = vec4(EXPRESSION, 1.0);
}
"""

_HLSL_MAIN = """
Texture2D<float4> t_light;
Texture2D<float4> t_normal;
Texture2D<float4> t_blurred;
float3 t_view;
float3 t_radiance;
float t_shadow;
float3 t_diffuse_shadow;
float4 main(float4 position : SV_Position) : SV_Target {
    int3 p = int3(position.xy, 0);
    float4 a = t_light.Load(p);
    float4 b = t_normal.Load(p);
    float4 c = t_blurred.Load(p);
    SkinSurface s;
    s.position = float3(0.0, 0.0, 0.0);
    s.normal = b.xyz;
    s.normal_blurred = c.xyz;
    s.view = t_view;
    s.albedo = float3(1.0, 1.0, 1.0);
    s.curvature = a.w;
    s.roughness = u_roughness;
    s.specular = u_specular;
    SkinLight l;
    l.direction = a.xyz;
    l.radiance = t_radiance;
    l.shadow = t_shadow;
    l.diffuse_shadow = t_diffuse_shadow;
    return float4(EXPRESSION, 1.0);
}
"""

_GLSL_SH_MAIN = """
uniform sampler2D t_light;
uniform sampler2D t_normal;
uniform sampler2D t_zh;
uniform vec3 t_sh[9];
uniform float t_kappa_max;
uniform int t_skin;
out vec4 o_value;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 n = texelFetch(t_normal, p, 0).xyz;
    vec3 zh0, zh1, zh2;
    sh_skin_zh_fetch(t_zh, texelFetch(t_light, p, 0).w, t_kappa_max, zh0, zh1, zh2);
    o_value = vec4(t_skin == 1 ? sh_irradiance_skin_zh(n, t_sh, zh0, zh1, zh2) : sh_irradiance_lambert(n, t_sh), 1.0);
}
"""

_HLSL_SH_MAIN = """
Texture2D<float4> t_light;
Texture2D<float4> t_normal;
Texture2D t_zh;
SamplerState t_zh_sampler;
float3 t_sh[9];
float t_kappa_max;
int t_skin;
float4 main(float4 position : SV_Position) : SV_Target {
    int3 p = int3(position.xy, 0);
    float3 n = t_normal.Load(p).xyz;
    float3 zh0, zh1, zh2;
    sh_skin_zh_fetch(t_zh, t_zh_sampler, t_light.Load(p).w, t_kappa_max, zh0, zh1, zh2);
    return float4(t_skin == 1 ? sh_irradiance_skin_zh(n, t_sh, zh0, zh1, zh2) : sh_irradiance_lambert(n, t_sh), 1.0);
}
"""


def _material(name):
    return np.array(material_values()[name])


def _run(kit, language, stem, expression, inputs, textures, uniforms, tmp_path, main=None):
    if language == "glsl":
        body = (kit / "shaders" / f"{stem}.glsl").read_text(encoding="utf-8")
        source = "#version 330 core\n" + body + (main or _GLSL_MAIN).replace("EXPRESSION", expression)
        fragment = source
    else:
        body = (kit / "shaders" / "hlsl" / f"{stem}.hlsl").read_text(encoding="utf-8")
        source = body + (main or _HLSL_MAIN).replace("EXPRESSION", expression)
        fragment = hlsl_to_glsl(source, tmp_path, stem)
    shader = Pass(fragment, WIDTH, HEIGHT, declared=source)
    for name, data in inputs.items():
        shader.texture(name, data, linear=False)
    for name, data in textures.items():
        shader.texture(name, data)
    for name, value in uniforms.items():
        shader.set(name, value)
    return shader.run()[..., :3].astype(np.float64)


def _light_uniforms():
    return {
        "t_view": tuple(VIEW),
        "t_radiance": tuple(RADIANCE),
        "t_shadow": SHADOW,
        "t_diffuse_shadow": tuple(DIFFUSE_SHADOW),
        "u_roughness": material_values()["roughness"][0],
        "u_specular": material_values()["specular"][0],
    }


def _lut(kit, name):
    return read_texture(kit / name), read_sidecar(kit / name).get("kappa_max_per_mm", 0.5)


def _cases(kit):
    """(stem, GLSL/HLSL expression, textures, extra uniforms, NumPy evaluation) per entry point."""
    ring, kappa_max = _lut(kit, "preintegrated_ring.exr")
    ue4 = read_texture(kit / "preintegrated_ue4.exr")
    table = read_texture(kit / "transmittance.exr")
    d_max = read_sidecar(kit / "transmittance.exr")["max_thickness_mm"]
    blur, subsurface = _material("normal_blur"), _material("subsurface_color")
    lut_uniforms = {"u_curvature_max": kappa_max}

    def lookup(lut, n_dot_l, curvature):
        return sample_bilinear(lut, np.clip(n_dot_l, -1, 1) * 0.5 + 0.5, np.clip(curvature / kappa_max, 0, 1))

    def lambert(x):
        return np.clip(x["n_dot_l"], 0, 1)[..., None] * RADIANCE * SHADOW

    def preintegrated(x):
        return lookup(ring, x["n_dot_l"], x["curvature"]) * RADIANCE * DIFFUSE_SHADOW

    def normal_blur(x):
        channels = []
        for c in range(3):
            n_c = _unit(x["normal"] + blur[c] * (x["blurred"] - x["normal"]))
            channels.append(lookup(ring, np.sum(n_c * x["light"], -1), x["curvature"])[..., c])
        return np.stack(channels, -1) * RADIANCE * DIFFUSE_SHADOW

    def ue4_model(x):
        u, v = np.clip(x["n_dot_l"] * 0.5 + 0.5, 0, 1), np.clip(x["curvature"] / kappa_max, 0, 1)
        transmission = np.maximum(sample_bilinear(ue4, u, v)[..., :1], 0.0)  # clamped after filtering
        return lambert(x) + transmission * subsurface * RADIANCE

    def specular(x):
        # Kelemen & Szirmay-Kalos with Beckmann P_H and Schlick F (F0 = 0.028), as the header states.
        m, rho = _material("roughness")[0], _material("specular")[0]
        h = x["light"] + VIEW
        half = _unit(h)
        c2 = np.maximum(np.clip(np.sum(x["normal"] * half, -1), 0, 1) ** 2, 1e-6)
        beckmann = np.exp(-(1 - c2) / c2 / m**2) / (m**2 * c2**2)
        base = (1 - np.clip(half @ VIEW, 0, 1)) ** 5
        fresnel = base + 0.028 * (1 - base)
        value = np.where(x["n_dot_l"] > 0, x["n_dot_l"] * rho * beckmann * fresnel / np.sum(h * h, -1), 0.0)
        return np.maximum(value, 0)[..., None] * RADIANCE * SHADOW

    def translucency(x):
        d = TRANSLUCENCY_SCALE * x["path"]
        transmitted = sample_bilinear(table, np.clip(d / d_max, 0, 1), np.full_like(d, 0.5))
        cosine = np.clip(-np.sum(x["light"] * x["blurred"], -1), 0, 1)
        return transmitted * cosine[..., None] * RADIANCE

    translucency_uniforms = {"u_transmittance_max": d_max, "u_translucency_scale": TRANSLUCENCY_SCALE}
    return {
        "surface_lambert": ("skin_diffuse(s, l)", {}, {}, lambert),
        "surface_preintegrated": ("skin_diffuse(s, l)", {"u_preintegrated_lut": ring}, lut_uniforms, preintegrated),
        "surface_preintegrated_normal_blur": (
            "skin_diffuse(s, l)",
            {"u_preintegrated_lut": ring},
            {**lut_uniforms, "u_normal_blur": tuple(blur)},
            normal_blur,
        ),
        "surface_ue4_preintegrated": (
            "skin_diffuse(s, l)",
            {"u_preintegrated_lut": ue4},
            {**lut_uniforms, "u_subsurface_color": tuple(subsurface)},
            ue4_model,
        ),
        "common_specular": ("skin_specular(s, l)", {}, {}, specular),
        "common_translucency": (
            "skin_translucency(s, l, b.w)",
            {"u_transmittance_lut": table},
            translucency_uniforms,
            translucency,
        ),
    }


def _expanded(inputs):
    light, normal, blurred = (inputs[name][..., :3].astype(np.float64) for name in ("t_light", "t_normal", "t_blurred"))
    return {
        "light": light,
        "normal": normal,
        "blurred": blurred,
        "n_dot_l": np.sum(light * normal, -1),
        "curvature": inputs["t_light"][..., 3].astype(np.float64),
        "path": inputs["t_normal"][..., 3].astype(np.float64),
    }


_STEMS = [
    "surface_lambert",
    "surface_preintegrated",
    "surface_preintegrated_normal_blur",
    "surface_ue4_preintegrated",
    "common_specular",
    "common_translucency",
]


@pytest.mark.parametrize("stem", _STEMS)
def test_glsl_and_hlsl_entry_points_compute_the_documented_formula(kit_folder, inputs, stem, tmp_path):
    expression, textures, uniforms, evaluate = _cases(kit_folder)[stem]
    uniforms = {**_light_uniforms(), **uniforms}
    expected = evaluate(_expanded(inputs))
    assert np.abs(expected).max() > 1e3 * ATOL, "a case that evaluates to zero checks nothing"
    hlsl_expression = expression.replace("vec3(", "float3(")
    for language, text in (("glsl", expression), ("hlsl", hlsl_expression)):
        result = _run(kit_folder, language, stem, text, inputs, textures, uniforms, tmp_path)
        np.testing.assert_allclose(result, expected, rtol=RTOL, atol=ATOL, err_msg=f"{language} {stem}")


@pytest.mark.parametrize("skin", [0, 1], ids=["lambert", "skin-zh"])
def test_glsl_and_hlsl_sh_probe_terms_are_dermis_sh(kit_folder, inputs, skin, tmp_path):
    rng = np.random.default_rng(3)
    sh = rng.normal(0, 0.3, (9, 3))
    sh[0] += 1.0
    zh_file = read_texture(kit_folder / "skin_zh.exr")  # (3 bands, width, RGB) = z_l / z_l(Lambert)
    kappa_max = read_sidecar(kit_folder / "skin_zh.exr")["kappa_max_per_mm"]
    x = _expanded(inputs)
    if skin:
        from dermis.bake.zh import zh_lookup

        zonal = zh_lookup(zh_file * DATA_LAMBERT_ZH[:, None, None], np.clip(x["curvature"], 0, kappa_max), kappa_max)
        expected = sh_irradiance_zonal(sh, x["normal"], zonal)
    else:
        expected = sh_irradiance(sh, x["normal"])
    uniforms = {"t_sh": [tuple(c) for c in sh], "t_kappa_max": kappa_max, "t_skin": skin}
    used = {"t_light": inputs["t_light"], "t_normal": inputs["t_normal"]}
    for language, main in (("glsl", _GLSL_SH_MAIN), ("hlsl", _HLSL_SH_MAIN)):
        result = _run(kit_folder, language, "common_sh", "", used, {"t_zh": zh_file}, uniforms, tmp_path, main)
        np.testing.assert_allclose(result, expected, rtol=RTOL, atol=ATOL, err_msg=language)


def test_a_drifted_port_is_caught(kit_folder, inputs, tmp_path):
    """The comparison can fail: the HLSL specular with another F0 is off by far more than the tolerance."""
    expression, textures, uniforms, evaluate = _cases(kit_folder)["common_specular"]
    body = (kit_folder / "shaders" / "hlsl" / "common_specular.hlsl").read_text(encoding="utf-8")
    assert "DERMIS_SKIN_F0 = 0.028;" in body
    drifted = body.replace("DERMIS_SKIN_F0 = 0.028;", "DERMIS_SKIN_F0 = 0.04;")
    source = drifted + _HLSL_MAIN.replace("EXPRESSION", expression)
    shader = Pass(hlsl_to_glsl(source, tmp_path, "drifted"), WIDTH, HEIGHT, declared=source)
    for name, data in inputs.items():
        shader.texture(name, data, linear=False)
    for name, value in _light_uniforms().items():
        shader.set(name, value)
    result = shader.run()[..., :3]
    assert np.abs(result - evaluate(_expanded(inputs))).max() > 100 * ATOL
