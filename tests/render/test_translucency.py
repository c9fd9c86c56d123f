"""Translucency through a flat slab of known thickness matches the profile's T(thickness).

A slab t mm thick faces the camera; a light behind it shines through. In lambert mode its front
face gets no direct light (N.L < 0, and it is in shadow), so the difference between renders with
and without translucency is exactly the transmitted term of Jimenez et al. (2010):
    albedo * E * T(d) * saturate(dot(L, -N)),
with E the light's radiance at the pixel (1/d^2 falloff), N the front normal (+z), L towards the
light and d the path through the slab along the light ray from the shrunk position:
(t - shrink) / |L.z|. T is the profile's own ``transmittance`` (the CPU reference, not the
shader's table). Tolerance: 0.5 % relative (the 256-texel table's linear interpolation and the
shadow map's texel quantisation of the back face's distance).
"""

from __future__ import annotations

import numpy as np
import pytest

from dermis.profiles import profile
from dermis.render.pipeline import CONSTANT_TRANSLUCENCY_SHRINK, render
from dermis.render.scene import scene_from_dict

SIZE = 64


def _slab_scene(thickness, light_type):
    light = {
        "type": light_type,
        "position": [0.0, 0.0, -40.0],
        "direction": [0.0, 0.0, 1.0],
        "intensity": 1600.0,
        "shadows": True,
        "cone": [40.0, 60.0],
    }
    return scene_from_dict(
        {
            "camera": {"position": [0.0, 0.0, 100.0], "fov_y": 8.0, "near": 10.0, "far": 300.0},
            "lights": [light],
            "objects": [
                {
                    "mesh": "slab",
                    "width": 40.0,
                    "height": 40.0,
                    "thickness": thickness,
                    "divisions": 8,
                    "albedo": [0.9, 0.6, 0.5],
                }
            ],
            "render": {"shadow_map_size": 1024},
        },
        "slab",
    )


@pytest.mark.parametrize("light_type", ["spot", "point"])
@pytest.mark.parametrize("thickness", [0.5, 1.5, 3.0])
def test_transmitted_light_matches_the_profile(renderer, thickness, light_type):
    deon = profile("dEon2007")
    scene = _slab_scene(thickness, light_type)
    lit = render(renderer, scene, "lambert", True, "none", SIZE, deon, aovs=True)
    dark = render(renderer, scene, "lambert", False, "none", SIZE, deon, aovs=True)
    assert np.all(dark.aovs["diffuse"] == 0.0), "the front face gets no direct light"
    position = lit.aovs["position"][..., :3]
    front = np.abs(position[..., 2] - 0.5 * thickness) < 1e-3
    assert front.sum() > 0.9 * SIZE * SIZE
    light = np.asarray(scene.lights[0].position)
    to_light = light - position[front]
    distance = np.linalg.norm(to_light, axis=1)
    to_light /= distance[:, None]
    irradiance = scene.lights[0].intensity / distance**2
    path = (thickness - CONSTANT_TRANSLUCENCY_SHRINK) / np.abs(to_light[:, 2])
    cosine = np.clip(-to_light[:, 2], 0.0, 1.0)
    albedo = np.asarray(scene.objects[0].albedo)
    expected = albedo * deon.transmittance(path) * (irradiance * cosine)[:, None]
    np.testing.assert_allclose(lit.aovs["diffuse"][front], expected, rtol=5e-3, atol=1e-6)


def test_thicker_slabs_transmit_less_and_redder(renderer):
    deon = profile("dEon2007")
    centre = []
    for thickness in (0.5, 2.0):
        result = render(renderer, _slab_scene(thickness, "spot"), "lambert", True, "none", SIZE, deon, aovs=True)
        centre.append(result.aovs["diffuse"][SIZE // 2, SIZE // 2])
    thin, thick = centre
    assert np.all(thick < thin)
    assert thick[0] / thick[2] > thin[0] / thin[2]
