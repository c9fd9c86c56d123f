"""Indirect pass: light probe diffuse (Lambert or skin zonal harmonics) and emitters' radiance
(``shaders/lighting_indirect.frag``), added into the lighting targets."""

from __future__ import annotations

from dermis.render.frame import bind_gbuffer
from dermis.render.tables import CONSTANT_CURVATURE_MAX
from dermis.shaders.codes import PROBE_MODES


def run(renderer, frame) -> None:
    import moderngl

    probe = frame.options.probe
    program = renderer.program(
        "fullscreen.vert",
        "lighting_indirect.frag",
        {"PROBE_MODE": PROBE_MODES.index(probe)},
        {"PROBE_SH": "common_sh.glsl" if probe != "none" else ""},
    )
    bind_gbuffer(frame, program)
    if probe != "none":
        from dermis.render.probe import probe_uniforms

        probe_uniforms(renderer, program, frame.scene, probe, frame.options.profile, CONSTANT_CURVATURE_MAX)
    renderer.fullscreen(program)
    renderer.ctx.disable(moderngl.BLEND)
    frame.diffuse = frame.targets["diffuse"]
