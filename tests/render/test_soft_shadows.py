"""Soft shadows from a light's size, against the geometric penumbra computed on the CPU, and
Penner's penumbra scattering on skin, against the profile's convolution of that penumbra.

A thin opaque plate (its edge along y at x = 0, height h) hangs over a receiving plane (z = 0),
lit from straight above by a spot light of radius R at height H (or a directional light of
angular diameter a). A receiver point at x sees the part of the light's disc beyond the line
through it and the plate's edge: the fraction of a disc cut by a chord, F(x / w), with the
penumbra width w = 2 R h / (H - h) (spot) or 2 tan(a / 2) h (directional), and

    F(t) = 1/2 + (u sqrt(1 - u^2) + arcsin u) / pi,   u = clamp(2 t, -1, 1).
"""

from __future__ import annotations

import numpy as np
import pytest

from dermis.profiles import profile
from dermis.render.pipeline import render
from dermis.render.scene import scene_from_dict

SIZE = 128
HEIGHT_LIGHT = 200.0
HEIGHT_PLATE = 40.0
PLATE = 0.2  # mm thick


def disc_visible_fraction(t):
    """F(t): visible fraction of a disc of unit diameter whose chord lies t beyond its centre."""
    u = np.clip(2.0 * np.asarray(t, dtype=np.float64), -1.0, 1.0)
    return 0.5 + (u * np.sqrt(1.0 - u * u) + np.arcsin(u)) / np.pi


def _light(kind, size, shadows):
    if kind == "spot":
        return {
            "type": "spot",
            "position": [0.0, 0.0, HEIGHT_LIGHT],
            "direction": [0.0, 0.0, -1.0],
            "intensity": HEIGHT_LIGHT**2,
            "cone": [50.0, 60.0],
            "shadows": shadows,
            "radius": size,
        }
    return {"type": "directional", "direction": [0.0, 0.0, -1.0], "shadows": shadows, "angular_diameter": size}


def _scene(kind, size, shadows, receiver="opaque", penumbra=True):
    return scene_from_dict(
        {
            # From the side of the lit half, low enough to see under the plate's edge.
            "camera": {
                "position": [120.0, 0.0, 100.0],
                "target": [0.0, 0.0, 0.0],
                "fov_y": 10.0,
                "near": 10.0,
                "far": 400.0,
            },
            "lights": [_light(kind, size, shadows)],
            "objects": [
                {"mesh": "plane", "width": 120.0, "height": 120.0, "kind": receiver, "albedo": [0.5, 0.5, 0.5]},
                {
                    "mesh": "slab",
                    "width": 60.0,
                    "height": 60.0,
                    "thickness": PLATE,
                    "position": [-30.0, 0.0, HEIGHT_PLATE],
                    "kind": "opaque",
                    "albedo": [0.5, 0.5, 0.5],
                },
            ],
            "material": {"specular": 0.0},
            "render": {"shadow_map_size": 1024, "penumbra": penumbra},
        },
        f"plate-{kind}",
    )


def _shadow_along_x(renderer, kind, size, mode="lambert", receiver="opaque", penumbra=True):
    """(x mm, per-channel shadow = shadowed / unshadowed diffuse) on the plane along y = 0."""
    deon = profile("dEon2007")
    lit = render(renderer, _scene(kind, size, True, receiver, penumbra), mode, False, "none", SIZE, deon, aovs=True)
    free = render(renderer, _scene(kind, size, False, receiver, penumbra), mode, False, "none", SIZE, deon, aovs=True)
    position = lit.aovs["position"]
    row = SIZE // 2
    on_plane = np.abs(position[row, :, 2]) < 1e-3
    x = position[row, on_plane, 0].astype(np.float64)
    shadow = lit.aovs["diffuse"][row, on_plane] / free.aovs["diffuse"][row, on_plane]
    return x, shadow.astype(np.float64)


def _width_10_90(x, v):
    """Distance between the 10 % and 90 % crossings of a rising profile, mm."""
    order = np.argsort(x)
    x, v = x[order], v[order]
    return float(np.interp(0.9, v, x) - np.interp(0.1, v, x))


@pytest.mark.parametrize(
    ("kind", "size", "width"),
    [
        ("spot", 10.0, 2 * 10.0 * HEIGHT_PLATE / (HEIGHT_LIGHT - HEIGHT_PLATE)),
        ("spot", 4.0, 2 * 4.0 * HEIGHT_PLATE / (HEIGHT_LIGHT - HEIGHT_PLATE)),
        ("directional", 6.0, 2 * np.tan(np.radians(3.0)) * HEIGHT_PLATE),
    ],
)
def test_penumbra_matches_the_geometric_penumbra_of_the_light_s_disc(renderer, kind, size, width):
    x, shadow = _shadow_along_x(renderer, kind, size)
    near = np.abs(x) < 2.0 * width
    assert near.sum() >= 12, "the penumbra spans enough pixels to measure"
    visibility = shadow[:, 1]
    expected = disc_visible_fraction(x / width)
    np.testing.assert_allclose(visibility[near], expected[near], atol=0.06)
    measured = _width_10_90(x[near], visibility[near])
    # F's 10-90 % width is 0.3050 w on each side of the centre (F(0.2525) = 0.9).
    geometric = _width_10_90(np.linspace(-width, width, 4001), disc_visible_fraction(np.linspace(-1, 1, 4001)))
    assert measured == pytest.approx(geometric, rel=0.15)
    assert np.all(visibility[x < -width] == 0.0) and np.all(visibility[x > width] == 1.0)


def test_a_larger_light_gives_a_proportionally_wider_penumbra(renderer):
    widths = []
    for radius in (4.0, 8.0):
        x, shadow = _shadow_along_x(renderer, "spot", radius)
        near = np.abs(x) < 8.0
        widths.append(_width_10_90(x[near], shadow[near, 1]))
    assert widths[1] / widths[0] == pytest.approx(2.0, rel=0.15)


@pytest.mark.parametrize("radius", [4.0, 10.0])
def test_penner_penumbra_on_flat_skin_is_the_profile_s_blur_of_the_soft_shadow(renderer, radius):
    # On flat skin, light arriving through a straight shadow edge scatters across it by the
    # profile's line integral K (Penner & Borshukov 2011): the scattered shadow is the soft
    # shadow convolved with K / Int K, evaluated here on the CPU from the frame without penumbra.
    x, scattered = _shadow_along_x(renderer, "spot", radius, "preintegrated", "skin", penumbra=True)
    _, soft = _shadow_along_x(renderer, "spot", radius, "preintegrated", "skin", penumbra=False)
    assert np.all(soft[:, 0] == soft[:, 1]), "without the penumbra the shadow is grey"
    order = np.argsort(x)
    x, scattered, soft = x[order], scattered[order], soft[:, 1][order]
    a = np.linspace(-40.0, 40.0, 8001)
    kernel = profile("dEon2007").line_integrated(a)
    kernel /= np.trapezoid(kernel, a, axis=0)
    expected = np.stack([np.trapezoid(np.interp(xi - a, x, soft)[:, None] * kernel, a, axis=0) for xi in x])
    near = np.abs(x) < 8.0
    np.testing.assert_allclose(scattered[near], expected[near], atol=0.05)
    # Red leaks into the shadow and out of the light: the signature of the scattered edge.
    umbra_side = near & (soft < 0.3)
    lit_side = near & (soft > 0.7)
    for side in (umbra_side, lit_side):
        lift = np.mean(scattered[side, 0] - soft[side])
        expected_lift = np.mean(expected[side, 0] - soft[side])
        assert abs(expected_lift) > 0.01
        assert lift == pytest.approx(expected_lift, rel=0.35)
    assert np.abs(scattered[near, 2] - soft[near]).max() < 0.06, "blue scatters least"


def test_face_shadow_edges_are_red_with_the_penumbra_and_grey_without(renderer):
    # The key light alone (no rim, no probe), with and without its shadow, in the pre-integrated
    # mode: shadowed / unshadowed green gives the soft shadow's visibility V per pixel.
    import dataclasses

    from dermis.render.scene import load_scene

    face = load_scene("face")
    key = face.lights[0]
    deon = profile("dEon2007")

    def frame(shadows, penumbra):
        scene = dataclasses.replace(face, lights=(dataclasses.replace(key, shadows=shadows),))
        return render(
            renderer, scene.with_settings(penumbra=penumbra), "preintegrated", False, "none", 160, deon, aovs=True
        ).aovs["diffuse"]

    scattered, grey, free = frame(True, True), frame(True, False), frame(False, False)
    lit_by_key = free[..., 1] > 0.02
    visibility = np.where(lit_by_key, grey[..., 1] / np.maximum(free[..., 1], 1e-9), np.nan)
    band = lit_by_key & (visibility > 0.02) & (visibility < 0.5)  # the dark half of the penumbrae
    lit = lit_by_key & (visibility > 0.999)
    assert band.sum() >= 20 and lit.sum() > 1000

    def red_over_green(image, where):
        return float(np.mean(image[where][:, 0] / image[where][:, 1]))

    # Without the penumbra the shadow only darkens: the same hue as the unshadowed light there (whose
    # red/green is that of the lit skin, give or take the pre-integrated LUT's own reddening).
    grey_ratio = red_over_green(grey, band)
    assert grey_ratio == pytest.approx(red_over_green(free, band), rel=1e-4), "grey shadow edges without it"
    assert grey_ratio == pytest.approx(red_over_green(grey, lit), rel=0.05)
    assert red_over_green(scattered, band) > 1.25 * grey_ratio, "red shadow edges with it"


def test_cli_penumbra_flag_switches_the_scene_setting(renderer, tmp_path, capsys):
    from dermis.cli.main import main
    from dermis.io import read_texture
    from dermis.render import render_scene
    from dermis.render.scene import load_scene

    frames = {}
    for flag in ("on", "off"):
        path = tmp_path / f"face_{flag}.exr"
        argv = ["render", "face", "--mode", "preintegrated", "--size", "40", "--penumbra", flag, "-o", str(path)]
        assert main(argv) == 0, capsys.readouterr().err
        frames[flag] = read_texture(path)[..., :3]
    for flag, penumbra in (("on", True), ("off", False)):
        expected = render_scene(load_scene("face").with_settings(penumbra=penumbra), mode="preintegrated", size=40)
        np.testing.assert_array_equal(frames[flag], expected.linear)
    assert np.abs(frames["on"] - frames["off"]).max() > 1e-3


@pytest.mark.parametrize(
    ("light", "message"),
    [
        ({"type": "directional", "radius": 5.0}, "angular_diameter"),
        ({"type": "spot", "angular_diameter": 1.0}, "radius"),
        ({"type": "point", "radius": -1.0}, "radius"),
        ({"type": "directional", "angular_diameter": 95.0}, "below 90"),
        ({"type": "spot", "radius": True}, "radius"),
    ],
)
def test_light_sizes_are_checked(light, message):
    from dermis.errors import DermisError

    with pytest.raises(DermisError, match=message):
        scene_from_dict({"lights": [light], "objects": [{"mesh": "sphere"}]}, "sizes")


def test_light_size_defaults_are_physical():
    scene = scene_from_dict(
        {"lights": [{"type": "directional"}, {"type": "spot"}], "objects": [{"mesh": "sphere"}]}, "defaults"
    )
    sun, lamp = scene.lights
    # The sun subtends 0.53 degrees: 2 tan(0.265 deg) = 9.25e-3 mm of penumbra per mm behind the occluder.
    assert sun.size == pytest.approx(9.25e-3, rel=1e-3)
    assert lamp.size == 20.0
    assert scene.settings.penumbra is True
