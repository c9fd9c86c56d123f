"""``dermis sh project`` and ``dermis bake zh`` through the CLI entry point."""

import json

import numpy as np
import pytest

import dermis
from dermis import DermisError
from dermis.bake.zh import bake_zh
from dermis.cli.main import main
from dermis.sh import DATA_LAMBERT_ZH, read_probe, sh_render_equirect, write_probe

COEFFICIENTS = np.random.default_rng(4).normal(size=(9, 3))


def test_project_npy_writes_the_coefficients(tmp_path, capsys):
    np.save(tmp_path / "env.npy", sh_render_equirect(COEFFICIENTS, 256, 512))
    assert main(["sh", "project", str(tmp_path / "env.npy"), "-o", str(tmp_path / "probe.json")]) == 0
    document = json.loads((tmp_path / "probe.json").read_text())
    assert document["format"] == "dermis-sh-probe" and "Condon-Shortley" in document["basis"]
    assert "+Y up" in document["axes"]
    np.testing.assert_allclose(document["coefficients"], COEFFICIENTS, atol=1e-4)
    out = capsys.readouterr().out
    assert "L2-2" in out and "wrote" in out


def test_probe_file_round_trip_and_errors(tmp_path):
    path = write_probe(tmp_path / "p.json", COEFFICIENTS, source="x.hdr", source_shape=(8, 16, 3))
    np.testing.assert_array_equal(read_probe(path), COEFFICIENTS)
    (tmp_path / "other.json").write_text('{"format": "something-else"}')
    with pytest.raises(DermisError, match="not a dermis SH probe"):
        read_probe(tmp_path / "other.json")
    (tmp_path / "bad.json").write_text('{"format": "dermis-sh-probe", "version": 1, "coefficients": [[1, 2]]}')
    with pytest.raises(DermisError, match="coefficients"):
        read_probe(tmp_path / "bad.json")
    with pytest.raises(DermisError, match="not found"):
        read_probe(tmp_path / "missing.json")
    with pytest.raises(DermisError, match="JSON"):
        write_probe(tmp_path / "p.txt", COEFFICIENTS, source="x", source_shape=(1,))


def test_project_band_limited_quadrature(tmp_path):
    np.save(tmp_path / "env.npy", sh_render_equirect(COEFFICIENTS, 32, 64))
    assert (
        main(
            ["sh", "project", str(tmp_path / "env.npy"), "--quadrature", "band-limited", "-o", str(tmp_path / "p.json")]
        )
        == 0
    )
    document = json.loads((tmp_path / "p.json").read_text())
    np.testing.assert_allclose(document["coefficients"], COEFFICIENTS, atol=1e-12)
    assert document["quadrature"].startswith("band-limited")


def test_project_exr(tmp_path):
    env = sh_render_equirect(COEFFICIENTS, 128, 256).astype(np.float32)
    dermis.write_texture(tmp_path / "env.exr", env, sidecar=False)
    assert main(["sh", "project", str(tmp_path / "env.exr"), "-o", str(tmp_path / "p.json")]) == 0
    np.testing.assert_allclose(json.loads((tmp_path / "p.json").read_text())["coefficients"], COEFFICIENTS, atol=5e-4)


def test_project_is_deterministic(tmp_path):
    np.save(tmp_path / "env.npy", np.ones((16, 32, 3)))
    for name in ("a.json", "b.json"):
        assert main(["sh", "project", str(tmp_path / "env.npy"), "-o", str(tmp_path / name)]) == 0
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()


@pytest.mark.parametrize(
    "args, message",
    [
        (["sh", "project", "missing.hdr"], "not found"),
        (["sh", "project", "env.txt"], "unsupported"),
        (["sh", "project", "env.npy", "-o", "probe.txt"], "JSON"),
        (["sh", "project", "env.npy", "-o", "no/such/folder/p.json"], "does not exist"),
    ],
)
def test_project_errors_are_one_line(tmp_path, monkeypatch, capsys, args, message):
    monkeypatch.chdir(tmp_path)
    np.save(tmp_path / "env.npy", np.ones((8, 16, 3)))
    (tmp_path / "env.txt").write_text("x")
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not (tmp_path / "probe.txt").exists()


def test_bake_zh_writes_the_band_factor_texture(tmp_path):
    assert main(["bake", "zh", "--size", "64", "-o", str(tmp_path / "zh.exr")]) == 0
    image = dermis.read_texture(tmp_path / "zh.exr")
    np.testing.assert_allclose(image * DATA_LAMBERT_ZH[:, None, None], bake_zh("dEon2007", 64), rtol=1e-6)
    sidecar = json.loads((tmp_path / "zh.exr.json").read_text())
    assert sidecar["zh_method"] == "sphere"
    assert (
        main(
            [
                "bake",
                "zh",
                "--size",
                "8",
                "--method",
                "seed-mc",
                "--samples",
                "500",
                "--format",
                "json",
                "-o",
                str(tmp_path / "mc"),
            ]
        )
        == 0
    )
    assert json.loads((tmp_path / "mc.json").read_text())["seed_mc_samples"] == 500


def test_bake_zh_bad_options(tmp_path, capsys):
    assert main(["bake", "zh", "--size", "0", "-o", str(tmp_path / "zh.exr")]) == 2
    assert main(["bake", "zh", "--method", "seed-mc", "--samples", "0", "-o", str(tmp_path / "zh.exr")]) == 2
    assert main(["bake", "zh", "--method", "ring", "--size", "8", "-o", str(tmp_path / "zh.png")]) == 2
    assert "use exr" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
