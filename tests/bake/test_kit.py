"""Tests of the skin kit (dermis.bake.kit.bake_kit)."""

import json

import numpy as np
import pytest

from _tools import validate_glsl, validate_hlsl
from dermis.bake.kit import KIT_SHADER_FUNCTIONS, KIT_STEPS, KitStep, bake_kit
from dermis.errors import DermisError
from dermis.io import read_sidecar, read_texture

SIZE = (32, 16)

# Every file a kit must hold (sidecars are checked separately), by what it is for.
EXPECTED_TEXTURES = {
    "preintegrated_ring.exr": (16, 32, 3),
    "preintegrated_ring.png": (16, 32, 3),
    "preintegrated_ring.ktx2": (16, 32, 3),
    "preintegrated_ring.dds": (16, 32, 3),
    "preintegrated_sphere.exr": (16, 32, 3),
    "preintegrated_sphere.png": (16, 32, 3),
    "preintegrated_ue4.exr": (16, 32, 1),
    "preintegrated_ue4.png": (16, 32, 1),
    "penumbra.exr": (16, 32, 3),
    "penumbra.png": (16, 32, 3),
    "transmittance.exr": (1, 32, 3),
    "transmittance.png": (1, 32, 3),
    "skin_zh.exr": (3, 16, 3),
    "skin_zh.ktx2": (3, 16, 3),
}
EXPECTED_TABLES = {
    "transmittance.json": (1, 32, 3),
    **{f"kernel_jimenez2015_{n}.json": (1, n, 4) for n in (11, 17, 25)},
    **{f"kernel_profile_{n}.json": (1, n, 4) for n in (11, 17, 25)},
    **{f"burley_disk_{n}.json": (1, n, 4) for n in (20, 40, 80)},
    **{f"burley_disk_{n}_weights.json": (1, n, 3) for n in (20, 40, 80)},
}
EXPECTED_SHADERS = [
    f"{stem}.{language}"
    for stem in [
        *(f"kernel_jimenez2015_{n}" for n in (11, 17, 25)),
        *(f"kernel_profile_{n}" for n in (11, 17, 25)),
        *(f"burley_disk_{n}" for n in (20, 40, 80)),
        *(f"burley_disk_{n}_weights" for n in (20, 40, 80)),
    ]
    for language in ("glsl", "hlsl")
]


@pytest.fixture(scope="module")
def kit(tmp_path_factory):
    folder = tmp_path_factory.mktemp("kit")
    calls = []
    paths = bake_kit("dEon2007", folder, progress=lambda *args: calls.append(args), size=SIZE)
    return folder, paths, calls


def test_kit_holds_every_artefact_with_its_sidecar(kit):
    folder, paths, _ = kit
    names = {path.name for path in folder.iterdir()}
    for name, shape in {**EXPECTED_TEXTURES, **EXPECTED_TABLES}.items():
        assert name in names, name
        assert read_texture(folder / name).shape == shape, name
    for name in [*EXPECTED_TEXTURES, *EXPECTED_SHADERS]:
        sidecar = read_sidecar(folder / name)
        assert sidecar is not None and sidecar["file"] == name, name
    assert {"profile.json", "README.txt", "shaders"} <= names
    files = sorted(path.relative_to(folder) for path in folder.rglob("*") if path.is_file())
    assert sorted(path.relative_to(folder) for path in paths) == files  # returned list = folder contents


def test_kit_textures_carry_axes_and_the_profile(kit):
    folder, _, _ = kit
    sidecar = read_sidecar(folder / "preintegrated_ring.exr")
    assert sidecar["profile"]["name"] == "dEon2007"
    assert [axis["name"] for axis in sidecar["axes"]] == ["n_dot_l", "curvature"]
    assert sidecar["axes"][1]["unit"] == "1/mm"
    assert sidecar["axes"][1]["last_texel_centre"] == pytest.approx(0.5 * (1 - 0.5 / SIZE[1]))
    assert sidecar["encoding"] == "linear"


def test_kit_formats_of_the_main_lut_agree(kit):
    folder, _, _ = kit
    exr = read_texture(folder / "preintegrated_ring.exr")
    # KTX2 and DDS hold the same half floats as the EXR; the PNG quantises the float data to
    # 1/65535, so it differs from the half floats by half rounding (2^-11 relative) plus that step.
    np.testing.assert_array_equal(read_texture(folder / "preintegrated_ring.ktx2"), exr)
    np.testing.assert_array_equal(read_texture(folder / "preintegrated_ring.dds"), exr)
    np.testing.assert_allclose(read_texture(folder / "preintegrated_ring.png"), exr, rtol=2.0**-11, atol=1 / 65535)
    # Flat-skin limit: the first row (smallest curvature) approaches Lambert's saturate(N.L).
    n_dot_l = 2 * (np.arange(SIZE[0]) + 0.5) / SIZE[0] - 1
    assert np.max(np.abs(exr[0, :, 0] - np.maximum(n_dot_l, 0))) < 0.1


def test_kit_kernel_matches_the_separable_sss_preset(kit):
    folder, _, _ = kit
    table = json.loads((folder / "kernel_jimenez2015_17.json").read_text())
    # First two rows of SeparableSSS.h's 17-tap preset (iryoku/separable-sss, SeparableSSS.h).
    np.testing.assert_allclose(table["data"][0][0], [0.536343, 0.624624, 0.748867, 0], rtol=1e-5)
    np.testing.assert_allclose(table["data"][0][1], [0.00317394, 0.000134823, 3.77269e-005, -2], rtol=1e-5)
    assert table["channels"] == ["weight_r", "weight_g", "weight_b", "offset_mm"]
    glsl = (folder / "kernel_jimenez2015_17.glsl").read_text()
    assert "const vec4 KERNEL_JIMENEZ2015_17[17] = vec4[17](" in glsl
    hlsl = (folder / "kernel_jimenez2015_17.hlsl").read_text()
    assert "static const float4 KERNEL_JIMENEZ2015_17[17] = {" in hlsl


def test_kit_readme_names_every_file_and_the_lookup(kit):
    folder, _, _ = kit
    readme = (folder / "README.txt").read_text()
    for path in folder.iterdir():
        assert path.name in readme, path.name
    assert "texture(lut, vec2(NdotL * 0.5 + 0.5, curvature / kappaMax))" in readme
    assert "linear" in readme


def test_kit_progress_reports_each_step(kit):
    _, _, calls = kit
    total = len(KIT_STEPS)
    assert [call[1] for call in calls] == list(range(total + 1))
    assert all(call[2] == total for call in calls)
    assert [call[0] for call in calls[:-1]] == [step.name for step in KIT_STEPS]


def test_kit_profile_file_round_trips(kit):
    import dermis

    folder, _, _ = kit
    loaded = dermis.profile(str(folder / "profile.json"))
    np.testing.assert_array_equal(loaded.reflectance([0.5, 2.0]), dermis.profile("dEon2007").reflectance([0.5, 2.0]))


def test_two_kits_are_byte_identical(kit, tmp_path):
    folder, _, _ = kit
    again = tmp_path / "again"
    bake_kit("dEon2007", again, size=SIZE)
    first = sorted(path.relative_to(folder) for path in folder.rglob("*") if path.is_file())
    assert sorted(path.relative_to(again) for path in again.rglob("*") if path.is_file()) == first
    for name in first:
        assert (folder / name).read_bytes() == (again / name).read_bytes(), name


def test_kit_steps_are_extensible(tmp_path):
    def bake_extra(kit):
        kit.write("extra", np.full((2, 3), 0.25), ["json"], {"texture": "an extra table"})

    step = KitStep("extra", bake_extra, lambda kit: "EXTRA\n  extra.json  a test table\n")
    paths = bake_kit("burley-hdrp", tmp_path, size=(4, 4), steps=(step,))
    assert [path.name for path in paths] == ["extra.json", "README.txt", "SHA256SUMS"]
    assert "EXTRA" in (tmp_path / "README.txt").read_text()
    np.testing.assert_array_equal(read_texture(tmp_path / "extra.json"), np.full((1, 2, 3), 0.25, np.float32))


@pytest.mark.parametrize(
    "size, kappa_max", [((0, 16), 0.5), ((16, 9000), 0.5), (("a", 4), 0.5), ((16, 16), 0.0), ((16, 16), -1.0)]
)
def test_bad_settings_create_nothing(tmp_path, size, kappa_max):
    target = tmp_path / "kit"
    with pytest.raises(DermisError):
        bake_kit("dEon2007", target, size=size, kappa_max=kappa_max)
    assert not target.exists()


def test_kit_refuses_a_file_as_folder(tmp_path):
    target = tmp_path / "kit"
    target.write_text("not a folder")
    with pytest.raises(DermisError):
        bake_kit("dEon2007", target, size=(4, 4))


def test_kit_refuses_an_unknown_profile(tmp_path):
    with pytest.raises(DermisError):
        bake_kit("no-such-profile", tmp_path / "kit", size=(4, 4))
    assert not (tmp_path / "kit").exists()


@pytest.mark.parametrize("stem", ["kernel_jimenez2015_17", "kernel_profile_25", "burley_disk_40_weights"])
def test_kit_shader_snippets_compile_in_a_blur(kit, tmp_path, stem):
    folder, _, _ = kit
    name = stem.upper()
    components = ".rgb" if "weights" not in stem else ""
    glsl = (
        "#version 330 core\nuniform sampler2D colour;\nin vec2 uv;\nout vec4 result;\n"
        + (folder / f"{stem}.glsl").read_text()
        + f"void main() {{\n    vec3 sum = vec3(0.0);\n"
        f"    for (int i = 0; i < {name}_WIDTH; ++i)\n"
        f"        sum += {name}[i]{components} * texture(colour, uv + vec2(float(i), 0.0)).rgb;\n"
        "    result = vec4(sum, 1.0);\n}\n"
    )
    (tmp_path / "blur.frag").write_text(glsl)
    done = validate_glsl(tmp_path / "blur.frag")
    assert done.returncode == 0, done.stdout + done.stderr
    hlsl = (
        "Texture2D colour : register(t0);\nSamplerState linearClamp : register(s0);\n"
        + (folder / f"{stem}.hlsl").read_text()
        + "float4 main(float4 position : SV_Position, float2 uv : TEXCOORD0) : SV_Target {\n"
        "    float3 sum = 0;\n"
        f"    for (int i = 0; i < {name}_WIDTH; ++i)\n"
        f"        sum += {name}[i]{components} * colour.SampleLevel(linearClamp, uv + float2(i, 0), 0).rgb;\n"
        "    return float4(sum, 1);\n}\n"
    )
    (tmp_path / "blur.hlsl").write_text(hlsl)
    done = validate_hlsl(tmp_path / "blur.hlsl")
    assert done.returncode == 0, done.stdout + done.stderr


@pytest.mark.parametrize("stem", KIT_SHADER_FUNCTIONS)
def test_kit_shader_functions_compile_as_pasted(kit, tmp_path, stem):
    folder, _, _ = kit
    glsl = "#version 330 core\n" + (folder / "shaders" / f"{stem}.glsl").read_text() + "\nvoid main() {}\n"
    assert "#include" not in glsl
    (tmp_path / "library.frag").write_text(glsl)
    done = validate_glsl(tmp_path / "library.frag")
    assert done.returncode == 0, done.stdout + done.stderr
    hlsl = (folder / "shaders" / "hlsl" / f"{stem}.hlsl").read_text() + "\nfloat4 main() : SV_Target { return 0; }\n"
    (tmp_path / "library.hlsl").write_text(hlsl)
    done = validate_hlsl(tmp_path / "library.hlsl")
    assert done.returncode == 0, done.stdout + done.stderr
    assert (folder / "shaders" / "post_sss_separable.frag").read_text().startswith("#version 330 core")
