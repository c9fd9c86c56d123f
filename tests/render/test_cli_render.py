"""``dermis render`` and ``dermis compare``: files written, determinism, one-line errors."""

from __future__ import annotations

import numpy as np
import pytest

from dermis.cli.main import main


def _run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_png_and_exr_outputs(renderer, tmp_path, capsys):
    from dermis.io import read_texture
    from dermis.render import render_scene

    png_path, exr_path = tmp_path / "frame.png", tmp_path / "frame.exr"
    assert _run(capsys, "render", "sphere", "--mode", "preintegrated", "--size", "48", "-o", str(png_path))[0] == 0
    assert _run(capsys, "render", "sphere", "--mode", "preintegrated", "--size", "48", "-o", str(exr_path))[0] == 0
    reference = render_scene("sphere", mode="preintegrated", size=48)
    np.testing.assert_array_equal(read_texture(exr_path)[..., :3], reference.linear)
    import png

    width, height, rows, _ = png.Reader(filename=str(png_path)).asRGB8()
    image = np.vstack([np.frombuffer(bytes(r), np.uint8) for r in rows]).reshape(height, width, 3)
    np.testing.assert_array_equal(image, reference.display)
    # The display frame is the tone-mapped linear frame: brighter radiance, brighter pixel.
    order = np.argsort(reference.linear[..., 1].ravel())
    assert np.all(np.diff(reference.display[..., 1].ravel()[order].astype(int)) >= -1)


def test_output_is_deterministic(renderer, tmp_path, capsys):
    first, second = tmp_path / "a.png", tmp_path / "b.png"
    for path in (first, second):
        assert (
            _run(capsys, "render", "ear", "--mode", "ssss", "--translucency", "on", "--size", "40", "-o", str(path))[0]
            == 0
        )
    assert first.read_bytes() == second.read_bytes()


def test_compare_writes_a_labelled_sheet(renderer, tmp_path, capsys):
    from dermis.render.compare import CONSTANT_CAPTION_HEIGHT, CONSTANT_GAP

    path = tmp_path / "sheet.png"
    code, out, _ = _run(
        capsys, "compare", "sphere", "--modes", "lambert,preintegrated", "--size", "40", "-o", str(path)
    )
    assert code == 0 and "lambert, preintegrated" in out
    import png

    width, height, _, _ = png.Reader(filename=str(path)).read()
    assert (width, height) == (2 * 40 + CONSTANT_GAP, 40 + CONSTANT_CAPTION_HEIGHT)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["render", "no-such-scene", "-o", "x.png"], "unknown scene"),
        (["render", "sphere", "--mode", "phong", "-o", "x.png"], "--mode"),
        (["render", "sphere", "--size", "0", "-o", "x.png"], "--size width"),
        (["render", "sphere", "--size", "big", "-o", "x.png"], "--size"),
        (["render", "sphere", "-o", "x.jpg"], ".exr or .png"),
        (["render", "sphere", "--probe", "lambert", "-o", "x.png"], "no [probe]"),
        (["render", "sphere", "--set", "roughness=7", "-o", "x.png"], "roughness"),
        (["render", "sphere", "--camera-position", "1,2", "-o", "x.png"], "--camera-position"),
        (["render", "sphere", "--profile", "nobody", "-o", "x.png"], "unknown profile"),
        (["compare", "sphere", "--modes", "lambert,lambert", "-o", "x.png"], "only once"),
        (["compare", "sphere", "--modes", "lambert", "-o", "x.exr"], ".png"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(renderer, tmp_path, capsys, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    code, _, err = _run(capsys, *argv)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("dermis: error:") and message in err
    assert not list(tmp_path.iterdir()), "nothing may be written on bad input"


def test_scene_file_errors(tmp_path):
    from dermis.errors import DermisError
    from dermis.render.scene import load_scene

    bad = tmp_path / "bad.toml"
    bad.write_text("[camera]\nfov_y = 200.0\n[[objects]]\nmesh = 'sphere'\n")
    with pytest.raises(DermisError, match="fov_y"):
        load_scene(bad)
    bad.write_text("[[objects]]\nmesh = 'sphere'\ncolour = [1, 1, 1]\n")
    with pytest.raises(DermisError, match="colour"):
        load_scene(bad)
    bad.write_text("[[objects]\n")
    with pytest.raises(DermisError, match="malformed"):
        load_scene(bad)
    with pytest.raises(DermisError, match="not found"):
        load_scene(tmp_path / "missing.toml")


@pytest.mark.parametrize(
    "keywords, message",
    [
        ({"mode": "phong"}, "unknown mode"),
        ({"probe": "sh9"}, "unknown probe mode"),
        ({"translucency": "yes"}, "True or False"),
        ({"size": (0, 16)}, "1..4096"),
        ({"size": "big"}, "size must be"),
        ({"profile": "nobody"}, "unknown profile"),
        ({"scene": "castle"}, "unknown scene"),
    ],
)
def test_api_rejects_bad_options(renderer, keywords, message):
    from dermis.errors import DermisError
    from dermis.render import render_scene

    arguments = {"scene": "sphere", "size": 16, **keywords}
    with pytest.raises(DermisError, match=message):
        render_scene(**arguments)
