"""Tests of ``dermis bake`` (dermis.cli.bake) through the CLI entry point."""

import json
from pathlib import Path

import numpy as np
import pytest

from dermis.cli.main import main
from dermis.io import read_sidecar, read_texture

# SeparableSSS.h (iryoku/separable-sss), 11-tap preset, first two rows: (r, g, b weight, offset).
PRESET_11_HEAD = [[0.560479, 0.669086, 0.784728, 0.0], [0.00471691, 0.000184771, 5.07566e-005, -2.0]]


def run(capsys, *argv):
    code = main(["bake", *map(str, argv)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize("name", ["lut.exr", "lut.png", "lut.ktx2", "lut.dds", "lut.npy", "lut.json"])
def test_preintegrated_writes_every_texture_format(tmp_path, capsys, name):
    target = tmp_path / name
    code, out, err = run(capsys, "preintegrated", "--size", "16x8", "-o", target)
    assert code == 0, err
    assert str(target) in out
    lut = read_texture(target)
    assert lut.shape == (8, 16, 3)
    # Penner's D is a weighted mean of saturate(cos): inside [0, 1], dark at N.L = -1, bright at 1.
    assert lut.min() >= -1e-12 and lut.max() <= 1
    assert np.all(lut[:, 0] < 0.05) and np.all(lut[:, -1] > 0.7)
    if not name.endswith(".json"):
        assert read_sidecar(target)["geometry"] == "ring"


def test_preintegrated_options_reach_the_baker(tmp_path, capsys):
    target = tmp_path / "ue4.exr"
    code, _, err = run(
        capsys,
        "preintegrated",
        "--geometry",
        "ue4",
        "--size",
        "8x4",
        "--kappa-max",
        "0.25",
        "--profile",
        "burley-hdrp",
        "-o",
        target,
    )
    assert code == 0, err
    assert read_texture(target).shape == (4, 8, 1)
    sidecar = read_sidecar(target)
    assert sidecar["kappa_max_per_mm"] == 0.25
    assert sidecar["profile"]["name"] == "burley-hdrp"
    assert sidecar["axes"][1]["first_texel_centre"] == pytest.approx(0.25 * 0.5 / 4)


def test_ue4_lut_as_png_is_clamped_like_an_unsigned_texture(tmp_path, capsys):
    signed, unsigned = tmp_path / "ue4.exr", tmp_path / "ue4.png"
    for target in (signed, unsigned):
        code, _, err = run(capsys, "preintegrated", "--geometry", "ue4", "--size", "16x8", "-o", target)
        assert code == 0, err
    exact = read_texture(signed)
    assert exact.min() < 0.0  # the lit side darkened by curvature
    np.testing.assert_allclose(read_texture(unsigned), np.clip(exact, 0.0, 1.0), atol=1e-3)  # half vs 16-bit
    assert "clamped" in read_sidecar(unsigned) and "clamped" not in read_sidecar(signed)


def test_explicit_format_matching_the_suffix(tmp_path, capsys):
    target = tmp_path / "lut.exr"
    code, _, err = run(capsys, "preintegrated", "--size", "8x8", "--format", "exr", "-o", target)
    assert code == 0, err
    assert read_sidecar(target)["format"]["name"] == "exr-float"


def test_format_adds_a_missing_suffix(tmp_path, capsys):
    code, _, err = run(capsys, "preintegrated", "--size", "8x8", "--format", "png16", "-o", tmp_path / "lut")
    assert code == 0, err
    assert read_texture(tmp_path / "lut.png").shape == (8, 8, 3)


@pytest.mark.parametrize("name", ["pen.exr", "pen.png", "pen.dds", "pen.json"])
def test_penumbra_writes_a_lut(tmp_path, capsys, name):
    target = tmp_path / name
    code, _, err = run(
        capsys, "penumbra", "--size", "16x8", "--sharpening", "4", "--max-inverse-width", "3", "-o", target
    )
    assert code == 0, err
    lut = read_texture(target)
    assert lut.shape == (8, 16, 3)
    # The scattered shadow rises from shadowed (p = 0) to lit (p = 1).
    assert np.all(np.diff(lut, axis=1) >= -1e-6)
    assert np.all(lut[:, 0] < 0.5) and np.all(lut[:, -1] > 0.5)
    if not name.endswith(".json"):
        sidecar = read_sidecar(target)
        assert sidecar["sharpening"] == 4 and sidecar["max_inverse_width_per_mm"] == 3


@pytest.mark.parametrize("size", ["32", "32x1"])
def test_transmittance_writes_a_1d_lut(tmp_path, capsys, size):
    target = tmp_path / "t.exr"
    code, _, err = run(
        capsys, "transmittance", "--profile", "burley-hdrp", "--size", size, "--max-thickness-mm", "4", "-o", target
    )
    assert code == 0, err
    lut = read_texture(target)
    assert lut.shape == (1, 32, 3)
    # Burley transmission (Christensen & Burley 2015) with A = 1 and HDRP's d, at the texel centres.
    d = np.array([0.7569, 0.3216, 0.2])
    t = 4 * (np.arange(32) + 0.5)[:, None] / 32
    np.testing.assert_allclose(lut[0], 0.25 * (np.exp(-t / d) + 3 * np.exp(-t / (3 * d))), rtol=2e-3)


@pytest.mark.parametrize("name", ["kernel.json", "kernel.npy", "kernel.exr"])
def test_kernel_default_is_the_separable_sss_kernel(tmp_path, capsys, name):
    target = tmp_path / name
    code, _, err = run(capsys, "kernel", "--samples", "11", "-o", target)
    assert code == 0, err
    kernel = read_texture(target)
    assert kernel.shape == (1, 11, 4)
    np.testing.assert_allclose(kernel[0, :2], PRESET_11_HEAD, rtol=1e-5)


@pytest.mark.parametrize(
    "language, declaration",
    [("glsl", "const vec4 SSS_KERNEL[17] = vec4[17]("), ("hlsl", "static const float4 SSS_KERNEL[17] = {")],
)
def test_kernel_shader_snippets(tmp_path, capsys, language, declaration):
    target = tmp_path / f"sss_kernel.{language}"
    code, _, err = run(capsys, "kernel", "--format", language, "-o", target)
    assert code == 0, err
    text = target.read_text()
    assert declaration in text
    assert text.count("4(") == 17  # one vec4(...) / float4(...) per tap
    assert read_sidecar(target)["channels"] == ["weight_r", "weight_g", "weight_b", "offset_mm"]


def test_kernel_of_a_profile(tmp_path, capsys):
    target = tmp_path / "burley.json"
    code, _, err = run(capsys, "kernel", "--profile", "burley-hdrp", "--samples", "9", "--radius-mm", "4", "-o", target)
    assert code == 0, err
    kernel = read_texture(target)[0]
    assert kernel[0, 3] == 0.0 and np.max(np.abs(kernel[:, 3])) == pytest.approx(4.0)
    np.testing.assert_allclose(kernel[:, :3].sum(axis=0), 1.0, atol=1e-5)
    assert json.loads(target.read_text())["parameters"]["profile"]["name"] == "burley-hdrp"


def test_kernel_strength_and_falloff(tmp_path, capsys):
    target = tmp_path / "k.json"
    code, _, err = run(capsys, "kernel", "--samples", "5", "--strength", "0", "--falloff", "1,0.5,0.25", "-o", target)
    assert code == 0, err
    kernel = read_texture(target)[0]
    np.testing.assert_array_equal(kernel[0, :3], 1.0)  # zero strength: the identity
    np.testing.assert_array_equal(kernel[1:, :3], 0.0)


def test_kit_writes_a_complete_folder(tmp_path, capsys):
    target = tmp_path / "kit"
    code, out, err = run(capsys, "kit", "--profile", "burley-hdrp", "--size", "8x8", "-o", target)
    assert code == 0, err
    names = {path.name for path in target.iterdir()}
    assert {
        "README.txt",
        "profile.json",
        "preintegrated_ring.exr",
        "preintegrated_ring.ktx2",
        "preintegrated_ring.dds",
        "preintegrated_ring.png",
        "kernel_jimenez2015_17.glsl",
        "shaders",
    } <= names
    assert f"wrote {sum(1 for path in target.rglob('*') if path.is_file())} files" in out
    assert read_texture(target / "preintegrated_sphere.exr").shape == (8, 8, 3)


@pytest.fixture
def bad_profile(tmp_path_factory):
    path = tmp_path_factory.mktemp("profiles") / "negative.json"
    path.write_text(json.dumps({"kind": "gaussian_sum", "variances_mm2": [-1.0], "weights_rgb": [[1, 1, 1]]}))
    return path


ERROR_CASES = {
    "unknown profile": ["preintegrated", "--profile", "no-such-skin", "-o", "{out}/a.exr"],
    "negative variance": ["preintegrated", "--profile", "{bad}", "-o", "{out}/a.exr"],
    "size zero": ["preintegrated", "--size", "0x16", "-o", "{out}/a.exr"],
    "size too large": ["preintegrated", "--size", "16x8193", "-o", "{out}/a.exr"],
    "malformed size": ["preintegrated", "--size", "16by16", "-o", "{out}/a.exr"],
    "negative size": ["preintegrated", "--size", "-16x16", "-o", "{out}/a.exr"],
    "unknown format": ["preintegrated", "--format", "tga", "-o", "{out}/a.tga"],
    "unknown suffix": ["preintegrated", "-o", "{out}/a.tga"],
    "format conflicts with suffix": ["preintegrated", "--format", "exr", "-o", "{out}/a.png"],
    "missing folder": ["preintegrated", "-o", "{out}/missing/a.exr"],
    "folder under a file": ["preintegrated", "-o", "{out}/plain.txt/a.exr"],
    "output is a folder": ["preintegrated", "--format", "exr", "-o", "{out}/sub.exr"],
    "bad kappa": ["preintegrated", "--size", "8x8", "--kappa-max", "-1", "-o", "{out}/a.exr"],
    "unknown geometry": ["preintegrated", "--geometry", "cube", "-o", "{out}/a.exr"],
    "too many texels for glsl": ["preintegrated", "--size", "128x64", "-o", "{out}/a.glsl"],
    "penumbra bad sharpening": ["penumbra", "--size", "8x8", "--sharpening", "0", "-o", "{out}/p.exr"],
    "penumbra bad width": ["penumbra", "--size", "8x8", "--max-inverse-width", "0", "-o", "{out}/p.exr"],
    "penumbra size": ["penumbra", "--size", "8x0", "-o", "{out}/p.exr"],
    "transmittance 2-D size": ["transmittance", "--size", "32x2", "-o", "{out}/t.exr"],
    "transmittance zero size": ["transmittance", "--size", "0", "-o", "{out}/t.exr"],
    "transmittance thickness": ["transmittance", "--max-thickness-mm", "-1", "-o", "{out}/t.exr"],
    "negative samples": ["kernel", "--samples", "-3", "-o", "{out}/k.json"],
    "even samples": ["kernel", "--samples", "16", "-o", "{out}/k.json"],
    "absurd samples": ["kernel", "--samples", "100001", "-o", "{out}/k.json"],
    "strength above one": ["kernel", "--strength", "1.5", "-o", "{out}/k.json"],
    "malformed strength": ["kernel", "--strength", "0.4,0.4", "-o", "{out}/k.json"],
    "zero falloff": ["kernel", "--falloff", "0", "-o", "{out}/k.json"],
    "falloff with profile": ["kernel", "--profile", "dEon2007", "--falloff", "1", "-o", "{out}/k.json"],
    "radius without profile": ["kernel", "--radius-mm", "3", "-o", "{out}/k.json"],
    "negative radius": ["kernel", "--profile", "dEon2007", "--radius-mm", "-3", "-o", "{out}/k.json"],
    "kernel as png": ["kernel", "-o", "{out}/k.png"],
    "kit into a file": ["kit", "--size", "4x4", "-o", "{out}/plain.txt"],
    "kit bad size": ["kit", "--size", "0x4", "-o", "{out}/kit"],
    "kit unknown profile": ["kit", "--profile", "nope", "-o", "{out}/kit"],
}


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux /proc, where nobody can create files")
@pytest.mark.parametrize("argv", [["kernel", "-o", "/proc/k.json"], ["kit", "--size", "4x4", "-o", "/proc/kit"]])
def test_unwritable_place_is_one_line_exit_2(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2 and len(err.splitlines()) == 1 and err.startswith("dermis: error: cannot "), err
    assert not Path(argv[-1]).exists()


@pytest.mark.parametrize("case", sorted(ERROR_CASES))
def test_bad_input_is_one_line_exit_2_and_no_file(tmp_path, capsys, bad_profile, case):
    (tmp_path / "plain.txt").write_text("a file")
    (tmp_path / "sub.exr").mkdir()
    before = sorted(path.relative_to(tmp_path) for path in tmp_path.rglob("*"))
    argv = [arg.format(out=tmp_path, bad=bad_profile) for arg in ERROR_CASES[case]]
    code, out, err = run(capsys, *argv)
    assert code == 2
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("dermis: error: "), err
    assert "Traceback" not in err and out == ""
    assert sorted(path.relative_to(tmp_path) for path in tmp_path.rglob("*")) == before
