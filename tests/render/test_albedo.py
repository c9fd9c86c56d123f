"""A profile's colour reaches the pixels: dark presets render dark, normalised profiles keep the
scene's albedo, and a scene can keep its own."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from dermis import profile
from dermis.profiles import GaussianSum
from dermis.render.pipeline import render
from dermis.render.scene import load_scene

SIZE = 96
#: Rec. 709 luminance weights (ITU-R BT.709).
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def skin_luminance(renderer, scene, profile_) -> float:
    frame = render(renderer, scene, "preintegrated", False, "none", SIZE, profile_, aovs=True)
    skin = frame.aovs["albedo"][..., 3] == 1.0
    return float((frame.linear[skin] @ LUMINANCE).mean())


def test_fitzpatrick_6_is_at_most_half_as_bright_as_fitzpatrick_1(renderer):
    scene = load_scene("sphere")
    light = skin_luminance(renderer, scene, profile("fitzpatrick-1"))
    dark = skin_luminance(renderer, scene, profile("fitzpatrick-6"))
    assert dark <= 0.5 * light


@pytest.mark.parametrize("name", ["fitzpatrick-3", "jensen-skin1"])
def test_the_gbuffer_albedo_is_the_profiles_total_reflectance(renderer, name):
    skin_profile = profile(name)
    frame = render(renderer, load_scene("sphere"), "lambert", False, "none", SIZE, skin_profile, aovs=True)
    skin = frame.aovs["albedo"][..., 3] == 1.0
    # The profile's own total (its quadrature over the plane), not the scene's [0.8, 0.52, 0.42].
    expected = [
        float(np.trapezoid(2 * np.pi * r * skin_profile.reflectance(r)[:, c], r))
        for c in range(3)
        for r in [np.linspace(0.0, 60.0, 600001)]
    ]
    np.testing.assert_allclose(frame.aovs["albedo"][skin][:, :3].mean(axis=0), expected, rtol=2e-3)


def test_a_normalised_profile_keeps_the_scenes_albedo(renderer):
    shape_only = GaussianSum([0.01, 0.1, 1.0], [[0.3, 0.3, 0.3], [0.3, 0.3, 0.3], [0.4, 0.4, 0.4]])
    frame = render(renderer, load_scene("sphere"), "lambert", False, "none", SIZE, shape_only, aovs=True)
    skin = frame.aovs["albedo"][..., 3] == 1.0
    np.testing.assert_allclose(
        frame.aovs["albedo"][skin][:, :3], np.broadcast_to([0.8, 0.52, 0.42], (skin.sum(), 3)), rtol=1e-6
    )


def test_a_scene_can_keep_its_own_albedo(renderer):
    scene = load_scene("sphere")
    scene = replace(scene, objects=tuple(replace(item, albedo_from_profile=False) for item in scene.objects))
    frame = render(renderer, scene, "lambert", False, "none", SIZE, profile("fitzpatrick-6"), aovs=True)
    skin = frame.aovs["albedo"][..., 3] == 1.0
    np.testing.assert_allclose(
        frame.aovs["albedo"][skin][:, :3], np.broadcast_to([0.8, 0.52, 0.42], (skin.sum(), 3)), rtol=1e-6
    )
