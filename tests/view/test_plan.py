"""The recorded plan is the headless renderer's frame: the same programs (files, defines, slots)
in the same passes, and per-light uniforms tagged with the light they belong to."""

from __future__ import annotations

import json

import pytest

from dermis.profiles import profile
from dermis.render.pipeline import MODES, render_scene, shared_renderer
from dermis.render.scene import load_scene
from dermis.view.plan import frame_plan


def _compiled_programs(scene: str, mode: str, translucency: bool) -> set:
    """(vertex, fragment, defines, slots) of every program the real renderer uses for a frame."""
    renderer = shared_renderer()
    used = set()
    original = renderer.program

    def spy(vertex, fragment, defines=None, slots=None):
        used.add((vertex, fragment, json.dumps(defines or {}, sort_keys=True), json.dumps(slots or {}, sort_keys=True)))
        return original(vertex, fragment, defines, slots)

    renderer.program = spy
    try:
        render_scene(scene, mode=mode, translucency=translucency, size=16)
    finally:
        del renderer.program
    return used


@pytest.mark.parametrize("mode", ["preintegrated", "ssss_disk"])
def test_the_plan_uses_the_programs_the_renderer_compiles(mode):
    header, recorder = frame_plan(load_scene("ear"), 16, 16, profile("dEon2007"), [mode], True, "none", "ring")
    recorded = {key for key in recorder._program_keys}
    assert recorded == _compiled_programs("ear", mode, True)
    # Every program the plan names is an ES 3.00 source of the library's files.
    assert all(p["fragment"].startswith("#version 300 es") for p in header["programs"])


def test_per_light_uniforms_carry_their_light_index():
    scene = load_scene("ear")  # a shadowed spot light (index 0) and a directional fill (index 1)
    header, _ = frame_plan(scene, 16, 16, profile("dEon2007"), ["lambert"], False, "none", "ring")
    commands = header["modes"]["lambert"]
    axes = [(c[2], c[3]) for c in commands if c[0] == "uniform" and c[1] == "u_light_axis"]
    lighting = axes[-len(scene.lights) :]  # the lighting pass's, after the shadow pass's
    assert [index for _, index in lighting] == [0, 1]
    for (axis, _), light in zip(lighting, scene.lights, strict=True):
        assert axis == pytest.approx(light.direction)
    radiance = [c[3] for c in commands if c[0] == "uniform" and c[1] == "u_light_radiance"]
    assert radiance == [0, 1]
    shadow = [c[3] for c in commands if c[0] == "uniform" and c[1] == "u_light_view_projection"]
    assert shadow and set(shadow) == {0}  # only the spot light casts a shadow


def test_every_mode_ends_by_presenting_the_display_target():
    header, _ = frame_plan(load_scene("sphere"), 16, 16, profile("dEon2007"), MODES, False, "none", "ring")
    for commands in header["modes"].values():
        op, framebuffer, texture = commands[-1]
        assert op == "present"
        assert header["textures"][texture]["label"] == "display"
        assert texture in header["framebuffers"][framebuffer]["colors"]
