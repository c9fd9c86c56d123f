"""Objects of kind "opaque" (not skin) are shaded as Lambert whatever the skin mode.

The skin models (pre-integrated LUT wrap, transmitted light through the shadow-map thickness, the
skin ZH under a probe) describe light scattering inside skin; an opaque object (an eye, a prop, a
floor) must not take them. So, on opaque pixels, every skin mode gives the lambert mode's diffuse
(to float32 rounding: the modes are separate shader programs, see tests/_tolerance.py), translucency
adds nothing, and the skin-zh probe gives the Lambert probe. A skin object
in the same scene does change with the mode (the check is not vacuous).
"""

from __future__ import annotations

import numpy as np
import pytest

from _tolerance import assert_float32_close
from dermis.profiles import profile
from dermis.render.pipeline import render
from dermis.render.scene import scene_from_dict

SIZE = 64


def _scene(kind: str, light: dict, probe: bool = False):
    data = {
        "camera": {"position": [0.0, 0.0, 100.0], "fov_y": 12.0, "near": 10.0, "far": 300.0},
        "lights": [light],
        "objects": [
            {"mesh": "sphere", "radius": 3.0, "position": [-4.0, 0.0, 0.0], "kind": kind, "albedo": [0.8, 0.6, 0.5]},
            {"mesh": "sphere", "radius": 3.0, "position": [4.0, 0.0, 0.0], "kind": "skin", "albedo": [0.8, 0.6, 0.5]},
        ],
        "render": {"shadow_map_size": 256},
    }
    if probe:
        sh = np.zeros((9, 3))
        sh[0], sh[3] = 1.0, 0.8  # constant plus a gradient along +x
        data["probe"] = {"position": [0.0, 0.0, 0.0], "sh": sh.tolist()}
    return scene_from_dict(data, f"opaque-{kind}")


SIDE_LIGHT = {"type": "directional", "direction": [-1.0, 0.0, -0.3], "intensity": 1.0, "shadows": True}
BACK_LIGHT = {"type": "point", "position": [0.0, 0.0, -30.0], "intensity": 900.0, "shadows": True}


def _masks(result):
    kind = result.aovs["albedo"][..., 3]
    x = result.aovs["position"][..., 0]
    opaque = (np.abs(kind - 3.0) < 0.5) & (x < 0.0)
    skin = (np.abs(kind - 1.0) < 0.5) & (x > 0.0)
    assert opaque.sum() > 100 and skin.sum() > 100
    return opaque, skin


@pytest.mark.parametrize("mode", ["preintegrated", "preintegrated_normal_blur", "ue4_preintegrated"])
def test_opaque_objects_ignore_the_skin_model(renderer, mode):
    deon = profile("dEon2007")
    scene = _scene("opaque", SIDE_LIGHT)
    lambert = render(renderer, scene, "lambert", False, "none", SIZE, deon, aovs=True)
    shaded = render(renderer, scene, mode, False, "none", SIZE, deon, aovs=True)
    opaque, skin = _masks(shaded)
    # 16 float32 roundings of the brightest opaque pixel (~2e-6 relative): a skin term is >= 1e-3
    diffuse = lambert.aovs["diffuse"][opaque]
    assert_float32_close(shaded.aovs["diffuse"][opaque], diffuse, ulps=16, scale=np.max(np.abs(diffuse)))
    assert np.max(np.abs(shaded.aovs["diffuse"][skin] - lambert.aovs["diffuse"][skin])) > 1e-3


def test_opaque_objects_transmit_no_light(renderer):
    deon = profile("dEon2007")
    scene = _scene("opaque", BACK_LIGHT)
    without = render(renderer, scene, "preintegrated", False, "none", SIZE, deon, aovs=True)
    with_ = render(renderer, scene, "preintegrated", True, "none", SIZE, deon, aovs=True)
    opaque, skin = _masks(with_)
    diffuse = without.aovs["diffuse"][opaque]
    assert_float32_close(with_.aovs["diffuse"][opaque], diffuse, ulps=16, scale=np.max(np.abs(diffuse)))
    assert np.max(with_.aovs["diffuse"][skin] - without.aovs["diffuse"][skin]) > 1e-3


def test_opaque_objects_take_the_lambert_probe(renderer):
    deon = profile("dEon2007")
    scene = _scene("opaque", {**SIDE_LIGHT, "intensity": 0.0}, probe=True)
    lambert = render(renderer, scene, "lambert", False, "lambert", SIZE, deon, aovs=True)
    skin_zh = render(renderer, scene, "lambert", False, "skin-zh", SIZE, deon, aovs=True)
    opaque, skin = _masks(skin_zh)
    np.testing.assert_allclose(skin_zh.aovs["diffuse"][opaque], lambert.aovs["diffuse"][opaque], rtol=0, atol=1e-7)
    assert np.max(np.abs(skin_zh.aovs["diffuse"][skin] - lambert.aovs["diffuse"][skin])) > 1e-3
