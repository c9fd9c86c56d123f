"""Composite pass: diffuse (after SSS) + specular = the linear frame (EXR); exposure, ACES fitted
tone map (Narkowicz 2015) and sRGB encoding = the display frame (PNG) (``shaders/post_composite.frag``)."""

from __future__ import annotations

from dermis.render.frame import bind_gbuffer
from dermis.shaders.codes import TEXTURE_UNITS


def run(renderer, frame) -> None:
    targets, settings = frame.targets, frame.scene.settings
    program = renderer.program("fullscreen.vert", "post_composite.frag")
    targets["fb_composite"].use()
    targets["fb_composite"].viewport = (0, 0, frame.width, frame.height)
    frame.diffuse.use(location=TEXTURE_UNITS["color"])
    targets["specular"].use(location=TEXTURE_UNITS["specular"])
    bind_gbuffer(frame, program, ("albedo",))
    program.set("u_diffuse", TEXTURE_UNITS["color"])
    program.set("u_specular", TEXTURE_UNITS["specular"])
    program.set("u_background", tuple(float(v) for v in settings.background))
    program.set("u_exposure", 2.0**settings.exposure)
    renderer.fullscreen(program)
