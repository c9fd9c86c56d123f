"""``dermis profile``: list, show, fit, plot, and one-line errors with exit code 2."""

import json

import numpy as np
import pytest

import dermis
from _published import DEON2007_VARIANCES
from dermis.cli.main import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, err):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dermis: error:")
    assert "Traceback" not in err


def test_list(capsys):
    code, out, _ = run(capsys, "profile", "list")
    assert code == 0
    for name in ("dEon2007", "burley-hdrp", "burley-ue4", "jensen-skin1", "jensen-skin2"):
        assert name in out
    assert "dipole" in out and "0.435956" in out  # skin1 red total, Jensen's closed form


def test_show_name_and_file(capsys, tmp_path):
    code, out, _ = run(capsys, "profile", "show", "jensen-skin1")
    assert code == 0 and "sigma_a_per_mm" in out and "total reflectance" in out
    csv = tmp_path / "m.csv"
    csv.write_text("radius_mm,r,g,b\n0,0.1,0.1,0.1\n1,0.05,0.04,0.02\n2,0.01,0.01,0.0\n3,0.001,0.0,0.0\n")
    code, out, _ = run(capsys, "profile", "show", str(csv))
    assert code == 0 and "tabulated" in out


def test_fit_writes_a_loadable_profile(capsys, tmp_path):
    output = tmp_path / "fit.json"
    code, out, _ = run(capsys, "profile", "fit", "dEon2007", "--gaussians", "6", "-o", str(output))
    assert code == 0 and "L1 of r R(r)" in out
    fitted = dermis.profile(str(output))
    np.testing.assert_allclose(fitted.variances, DEON2007_VARIANCES, rtol=1e-3)
    assert json.loads(output.read_text())["kind"] == "gaussian_sum"


def test_plot_is_a_deterministic_png(capsys, tmp_path):
    first, second = tmp_path / "a.png", tmp_path / "b.png"
    assert run(capsys, "profile", "plot", "burley-hdrp", "-o", str(first), "--fit", "4")[0] == 0
    assert run(capsys, "profile", "plot", "burley-hdrp", "-o", str(second), "--fit", "4")[0] == 0
    data = first.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert data == second.read_bytes()
    assert b"Software" not in data
    # The fitted curves change the picture.
    third = tmp_path / "c.png"
    assert run(capsys, "profile", "plot", "burley-hdrp", "-o", str(third))[0] == 0
    assert third.read_bytes() != data


@pytest.mark.parametrize(
    "argv",
    [
        ["profile", "show", "no-such-profile"],
        ["profile", "show", "missing.json"],
        ["profile", "fit", "dEon2007", "--gaussians", "0", "-o", "x.json"],
        ["profile", "fit", "dEon2007", "--gaussians", "3"],
        ["profile", "plot", "dEon2007", "-o", "picture.jpg"],
        ["profile", "plot", "dEon2007", "-o", "no-such-folder/x.png"],
        ["profile", "plot", "dEon2007", "-o", "x.png", "--r-max", "-2"],
        ["profile", "nonsense"],
    ],
)
def test_bad_input_gives_exit_2_and_one_line(capsys, tmp_path, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, *argv)
    assert_one_line_error(code, err)
    assert not any(tmp_path.iterdir())  # nothing half-written


def test_malformed_json_gives_exit_2(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(
        '{"kind": "dipole", "sigma_a_per_mm": [0.1, 0.1, 0.1], "sigma_s_prime_per_mm": [1, 1, 1], "eta": -1}'
    )
    code, _, err = run(capsys, "profile", "show", str(bad))
    assert_one_line_error(code, err)
    assert "eta" in err


@pytest.mark.parametrize("r_max", [0.0, -1.0, float("nan"), float("inf")])
def test_plot_profile_rejects_bad_range(r_max):
    from dermis.profiles.plot import plot_profile

    with pytest.raises(dermis.DermisError, match="r_max"):
        plot_profile(dermis.profile("dEon2007"), r_max=r_max)
