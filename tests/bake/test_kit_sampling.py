"""The kit's files hold what its README and sidecars say, and its shaders read them that way.

Each texture is sampled at a documented texel and compared with the baker's evaluate function at
the documented coordinate, or with published reference values (d'Eon & Luebke 2007 profile, red
channel, r = 2 mm: ring D = 0.4714 / sphere D = 0.4346 at N.L = 0.5, ring 0.0650 / sphere 0.0523
at N.L = -0.5; sphere band factors s_1 = 0.7647, s_2 = 0.5914). The kit's translucency shader is
run on the GPU against the kit's own transmittance table.
"""

from __future__ import annotations

import numpy as np
import pytest

from _tools import shared_gl_context
from dermis import profile
from dermis.bake.kit import KIT_STEPS, bake_kit
from dermis.bake.penumbra import evaluate_penumbra
from dermis.bake.preintegrated import evaluate_preintegrated
from dermis.io import read_sidecar, read_texture

STEPS = {step.name: step for step in KIT_STEPS}
# kappa_max chosen so that row 3 of 4 has its centre at 0.5/mm (r = 2 mm): 0.5 * 4 / 3.5.
ANCHOR_KAPPA_MAX = 0.5 * 4 / 3.5
HALF = 2e-3  # half-float storage of values below 1


def _steps(*names):
    return tuple(STEPS[name] for name in names)


@pytest.fixture(scope="module")
def anchor_kit(tmp_path_factory):
    folder = tmp_path_factory.mktemp("anchor_kit")
    steps = _steps(
        "pre-integrated LUT, ring", "pre-integrated LUT, sphere", "UE4 grey LUT", "skin ZH transfer for SH probes"
    )
    bake_kit("dEon2007", folder, size=(2, 4), kappa_max=ANCHOR_KAPPA_MAX, steps=steps)
    return folder


def _axis_value(axis: dict, index: int) -> float:
    assert axis.get("spacing", "linear") == "linear"
    first, last = axis["first_texel_centre"], axis["last_texel_centre"]
    return first + (last - first) * index / max(axis["size"] - 1, 1)


def test_preintegrated_texels_match_the_published_values(anchor_kit):
    ring = read_texture(anchor_kit / "preintegrated_ring.exr")
    sphere = read_texture(anchor_kit / "preintegrated_sphere.exr")
    # width 2: columns at N.L = -0.5 and 0.5; row 3 at curvature 0.5/mm.
    np.testing.assert_allclose(ring[3, :, 0], [0.0650, 0.4714], atol=HALF)
    np.testing.assert_allclose(sphere[3, :, 0], [0.0523, 0.4346], atol=HALF)
    ue4 = read_texture(anchor_kit / "preintegrated_ue4.exr")
    luminance = ring[3] @ np.array([0.2126, 0.7152, 0.0722])
    np.testing.assert_allclose(ue4[3, :, 0], luminance - np.array([0.0, 0.5]), atol=2 * HALF)


def test_zh_texels_are_the_sphere_band_factors(anchor_kit):
    zh = read_texture(anchor_kit / "skin_zh.exr")  # (3 bands, 4 curvatures, RGB)
    np.testing.assert_allclose(zh[:, 3, 0], [1.0, 0.7647, 0.5914], atol=HALF)
    # Independent closed form for the von Mises-Fisher lobes, kappa_i = r^2 / v_i at r = 2 mm.
    deon = profile("dEon2007")
    variances, weights = deon.gaussians
    k = 4.0 / variances
    mass = 1.0 - np.exp(-2.0 * k)
    k1 = 1.0 / np.tanh(k) - 1.0 / k
    k2 = 1.0 - 3.0 * k1 / k
    lobe = mass[:, None] * weights
    np.testing.assert_allclose(zh[1, 3], (lobe * k1[:, None]).sum(0) / lobe.sum(0), atol=HALF)
    np.testing.assert_allclose(zh[2, 3], (lobe * k2[:, None]).sum(0) / lobe.sum(0), atol=HALF)


@pytest.fixture(scope="module")
def sized_kit(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sized_kit")
    steps = _steps("pre-integrated LUT, ring", "penumbra LUT", "transmittance LUT", "shader functions")
    bake_kit("dEon2007", folder, size=(256, 8), steps=steps)
    return folder


@pytest.mark.parametrize("name", ["preintegrated_ring.exr", "penumbra.exr"])
def test_lut_texels_sit_at_their_sidecar_coordinates(sized_kit, name):
    lut = read_texture(sized_kit / name)
    meta = read_sidecar(sized_kit / name)
    u_axis, v_axis = meta["axes"]
    for row, column in [(0, 3), (5, 128), (7, 250)]:
        u, v = _axis_value(u_axis, column), _axis_value(v_axis, row)
        if name.startswith("preintegrated"):
            expected = evaluate_preintegrated("dEon2007", u, v)
        else:
            expected = evaluate_penumbra("dEon2007", u, v)
        np.testing.assert_allclose(lut[row, column], expected, atol=HALF)


def test_transmittance_texels_sit_at_their_sidecar_coordinates(sized_kit):
    table = read_texture(sized_kit / "transmittance.json")[0]
    axis = read_sidecar(sized_kit / "transmittance.exr")["axes"][0]
    deon = profile("dEon2007")
    for index in (0, 100, 255):
        np.testing.assert_allclose(table[index], deon.transmittance(_axis_value(axis, index)), rtol=1e-6, atol=1e-7)


_VERTEX = """#version 330 core
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
"""


def test_kit_translucency_shader_reads_the_kit_table(sized_kit):
    """shaders/common_translucency.glsl with transmittance.exr bound as the README says."""
    import moderngl

    ctx = shared_gl_context()
    samples = 64
    fragment = (
        "#version 330 core\n"
        + (sized_kit / "shaders" / "common_translucency.glsl").read_text()
        + "\nuniform float u_probe_max;\nout vec4 o_value;\n"
        f"void main() {{\n    float d = u_probe_max * (gl_FragCoord.x - 0.5) / {samples - 1}.0;\n"
        "    o_value = vec4(skin_transmittance(d), 1.0);\n}\n"
    )
    program = ctx.program(vertex_shader=_VERTEX, fragment_shader=fragment)
    table = read_texture(sized_kit / "transmittance.exr")  # (1, 256, 3)
    texture = ctx.texture((table.shape[1], 1), 3, np.ascontiguousarray(table, np.float32).tobytes(), dtype="f4")
    texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
    texture.repeat_x = texture.repeat_y = False
    texture.use(location=0)
    program["u_transmittance_lut"].value = 0
    program["u_transmittance_max"].value = 8.15  # the value the README gives
    program["u_probe_max"].value = 4.0
    target = ctx.texture((samples, 1), 4, dtype="f4")
    framebuffer = ctx.framebuffer([target])
    framebuffer.use()
    framebuffer.viewport = (0, 0, samples, 1)
    ctx.disable(moderngl.BLEND)
    ctx.vertex_array(program, []).render(vertices=3)
    result = np.frombuffer(target.read(), np.float32).reshape(samples, 4)[:, :3]
    for resource in (framebuffer, target, texture, program):
        resource.release()
    d = 4.0 * np.arange(samples) / (samples - 1)
    # The README's lookup: linear interpolation between texel centres t_i = 8.15 (i + 0.5) / 256.
    centres = 8.15 * (np.arange(256) + 0.5) / 256
    documented = np.stack([np.interp(d, centres, table[0, :, c]) for c in range(3)], axis=-1)
    np.testing.assert_allclose(result, documented, atol=3e-3)
    # And that is the profile's T(d), to the table's resolution (0.032 mm between texels).
    np.testing.assert_allclose(result, profile("dEon2007").transmittance(d), atol=0.03)
