"""Shadow maps: a sphere over a plane, for each light type.

Plane pixels far from the shadow must equal the unshadowed Lambert value (no acne; to float32
rounding, as the frames come from two shader programs: tests/_tolerance.py), the
plane right below the sphere (on the light's axis) must be black, and the lit side of the sphere
must not shadow itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from _tolerance import assert_float32_close
from dermis.profiles import profile
from dermis.render.pipeline import render
from dermis.render.scene import scene_from_dict

SIZE = 96

LIGHTS = {
    "directional": {"type": "directional", "direction": [0.0, 0.0, -1.0]},
    "spot": {
        "type": "spot",
        "position": [0.0, 0.0, 60.0],
        "direction": [0.0, 0.0, -1.0],
        "intensity": 3600.0,
        "cone": [50.0, 60.0],
    },
    "point": {"type": "point", "position": [0.0, 0.0, 60.0], "intensity": 3600.0},
}


def _scene(light_type, shadows):
    return scene_from_dict(
        {
            "camera": {
                "position": [0.0, -120.0, 90.0],
                "target": [0.0, 0.0, 0.0],
                "up": [0.0, 0.0, 1.0],
                "fov_y": 30.0,
                "near": 10.0,
                "far": 400.0,
            },
            "lights": [{**LIGHTS[light_type], "shadows": shadows}],
            "objects": [
                {"mesh": "plane", "width": 80.0, "height": 80.0, "kind": "opaque", "albedo": [0.5, 0.5, 0.5]},
                {
                    "mesh": "sphere",
                    "radius": 6.0,
                    "position": [0.0, 0.0, 15.0],
                    "kind": "opaque",
                    "albedo": [0.5, 0.5, 0.5],
                },
            ],
        },
        f"shadow-{light_type}",
    )


@pytest.mark.parametrize("light_type", sorted(LIGHTS))
def test_sphere_shadows_the_plane_without_acne(renderer, light_type):
    deon = profile("dEon2007")
    lit = render(renderer, _scene(light_type, True), "lambert", False, "none", SIZE, deon, aovs=True)
    free = render(renderer, _scene(light_type, False), "lambert", False, "none", SIZE, deon, aovs=True)
    position = lit.aovs["position"][..., :3]
    drawn = np.abs(lit.aovs["albedo"][..., 3] - 3.0) < 0.5
    on_plane = drawn & (np.abs(position[..., 2]) < 1e-3)
    radial = np.linalg.norm(position[..., :2], axis=-1)
    below = on_plane & (radial < 3.0)
    # The default 10 mm light's penumbra ends 11.9 mm from the axis (the sphere's outer tangents
    # from the light's rim); percentage-closer soft shadows widen it a little.
    far = on_plane & (radial > 16.0)
    assert below.sum() > 3 and far.sum() > 1000
    assert np.all(lit.aovs["diffuse"][below] == 0.0), "the plane under the sphere is in shadow"
    assert np.all(free.aovs["diffuse"][below] > 0.0)
    # 16 float32 roundings of the brightest pixel (~2e-6 relative); acne darkens a texel by >= 1/9
    scale = np.max(np.abs(free.aovs["diffuse"]))
    assert_float32_close(lit.aovs["diffuse"][far], free.aovs["diffuse"][far], ulps=16, scale=scale)
    on_sphere = drawn & (np.abs(np.linalg.norm(position - [0.0, 0.0, 15.0], axis=-1) - 6.0) < 0.05)
    facing = on_sphere & (lit.aovs["blurred"][..., 2] > 0.3)
    assert facing.sum() > 20
    assert_float32_close(lit.aovs["diffuse"][facing], free.aovs["diffuse"][facing], ulps=16, scale=scale)
