"""The scanned head: its scale, its maps' conventions, and what its two scenes must show."""

from __future__ import annotations

import numpy as np
import pytest

from dermis.render.head import _head_arrays, head_mesh
from dermis.render.pipeline import MODES, render
from dermis.render.scene import load_scene

SIZE = 160
#: The left ear's box in world mm (dermis.render.head's axes: +Y up, the face towards +Z).
EAR_BOX = (np.array([-95.0, 28.0, -36.0]), np.array([-70.0, 112.0, 22.0]))


def test_the_head_is_an_adults_size_in_mm():
    positions = head_mesh().positions
    # The cranium above the ears (the file's top at 191 mm): breadth and length of an adult head.
    band = positions[(positions[:, 1] > 105.0) & (positions[:, 1] < 130.0)]
    breadth = band[:, 0].max() - band[:, 0].min()
    length = band[:, 2].max() - band[:, 2].min()
    assert 140.0 < breadth < 160.0 and 180.0 < length < 205.0


def test_the_normal_map_is_in_opengls_convention():
    """A normal map made from a height field h holds (-dh/du, -dh/dv) over n_z, a field without
    curl; read with the other green sign it has curl. Rows are v (row 0 at v = 0), columns u."""
    normal_map = _head_arrays()[6]
    n = normal_map * 2.0 - 1.0
    slope_u = -n[..., 0] / np.maximum(n[..., 2], 0.2)
    slope_v = -n[..., 1] / np.maximum(n[..., 2], 0.2)

    def curl(green_sign: float) -> float:
        return float(np.sqrt(np.mean((np.gradient(slope_u, axis=0) - np.gradient(green_sign * slope_v, axis=1)) ** 2)))

    assert curl(1.0) < 0.8 * curl(-1.0)


def test_the_maps_are_the_uv_layout_of_the_mesh():
    """The nose tip (the vertex nearest the camera) samples the albedo's nose, not the beard: the
    albedo there is lighter than the map's median (the beard and eyebrows are darker)."""
    mesh = head_mesh()
    u, v = mesh.uvs[np.argmax(mesh.positions[:, 2])]
    albedo = mesh.albedo_map
    row, column = int(v * albedo.shape[0]), int(u * albedo.shape[1])
    assert 0.3 < v < 0.8
    assert albedo[row, column].mean() > np.median(albedo.mean(axis=2))


@pytest.fixture(scope="module")
def head_frames(renderer):
    from dermis import profile

    scene = load_scene("head")
    deon = profile("dEon2007")
    return {mode: render(renderer, scene, mode, None, None, SIZE, deon, aovs=True) for mode in MODES}


@pytest.mark.parametrize("mode", MODES)
def test_no_skin_pixel_of_the_head_is_black_under_its_default_light(head_frames, mode):
    frame = head_frames[mode]
    skin = frame.aovs["albedo"][..., 3] == 1.0
    assert skin.sum() > 0.2 * SIZE * SIZE
    assert frame.linear[skin].min() > 0.0


def test_the_specular_map_shapes_the_highlight(head_frames):
    """The G-buffer carries the map's texel to the lighting pass, and where the map is (nearly) 0
    there is (nearly) no highlight."""
    frame = head_frames["preintegrated"]
    skin = frame.aovs["albedo"][..., 3] == 1.0
    scale = frame.aovs["blurred"][..., 3][skin]
    assert scale.min() >= 0.0 and scale.max() <= 1.0 and 0.1 < np.median(scale) < 0.5
    dark = skin & (frame.aovs["blurred"][..., 3] < 0.02)
    assert dark.sum() > 20
    assert frame.aovs["specular"][dark].max() < 0.05 * frame.aovs["specular"][skin].max()


def test_backlit_translucency_reddens_the_ears_and_almost_nothing_else(renderer):
    from dermis import profile

    scene = load_scene("head-backlit")
    deon = profile("dEon2007")
    assert scene.settings.translucency
    lit = render(renderer, scene, "preintegrated", None, None, 256, deon, aovs=True)
    dark = render(renderer, scene, "preintegrated", False, None, 256, deon, aovs=True)
    added = lit.linear - dark.linear
    assert added.min() >= -1e-6
    position = lit.aovs["position"][..., :3]
    ear = np.all((position > EAR_BOX[0]) & (position < EAR_BOX[1]), axis=-1) & (lit.aovs["albedo"][..., 3] == 1.0)
    assert ear.sum() > 200
    total = added.sum(axis=(0, 1))
    in_ear = added[ear].sum(axis=0)
    assert in_ear[0] > 0.6 * total[0], "most of the transmitted light is in the ear"
    assert in_ear[0] > 3.0 * in_ear[1] and in_ear[0] > 3.0 * in_ear[2], "and it is red"
