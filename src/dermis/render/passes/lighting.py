"""Lighting pass: one full-screen draw per light, added into a diffuse and a separate specular
HDR target; the mode's ``surface_*.glsl`` file gives the diffuse term; translucency from the
shadow map (``shaders/lighting.frag``)."""

from __future__ import annotations

import math

import numpy as np

from dermis.render.frame import bind_gbuffer
from dermis.render.passes.gbuffer import material_uniforms
from dermis.render.passes.shadow import light_uniforms
from dermis.render.soft_shadows import light_shadow_uniforms, penumbra_enabled, penumbra_uniforms
from dermis.render.tables import CONSTANT_CURVATURE_MAX, lut_texture, transmittance_texture
from dermis.shaders.codes import TEXTURE_UNITS

#: Shading modes and the surface file each uses for skin_diffuse. The screen-space SSS modes light
#: with Lambert and scatter the result afterwards (Jimenez et al. 2015; Golubev 2018).
MODE_SURFACES = {
    "lambert": "surface_lambert.glsl",
    "ue4_preintegrated": "surface_ue4_preintegrated.glsl",
    "preintegrated": "surface_preintegrated.glsl",
    "preintegrated_normal_blur": "surface_preintegrated_normal_blur.glsl",
    "ssss": "surface_lambert.glsl",
    "ssss_disk": "surface_lambert.glsl",
}
#: Modes that read a pre-integrated LUT.
LUT_MODES = ("ue4_preintegrated", "preintegrated", "preintegrated_normal_blur")

#: Translucency position shrink along the normal, mm (Jimenez et al. 2010 use 0.005 scene units).
CONSTANT_TRANSLUCENCY_SHRINK = 0.005
#: Shadow-map comparison bias, mm.
CONSTANT_SHADOW_BIAS = 0.05


def run(renderer, frame) -> None:
    import moderngl

    ctx = renderer.ctx
    options, settings, targets = frame.options, frame.scene.settings, frame.targets
    penumbra = penumbra_enabled(frame.scene, options.mode)
    program = renderer.program(
        "fullscreen.vert",
        "lighting.frag",
        {"TRANSLUCENCY": int(options.translucency), "PENUMBRA": int(penumbra)},
        {"SKIN_SURFACE": MODE_SURFACES[options.mode]},
    )
    targets["fb_lighting"].use()
    targets["fb_lighting"].viewport = (0, 0, frame.width, frame.height)
    targets["fb_lighting"].clear(0.0, 0.0, 0.0, 0.0)
    ctx.enable(moderngl.BLEND)
    ctx.blend_func = moderngl.ONE, moderngl.ONE
    bind_gbuffer(frame, program)
    program.set("u_camera_position", tuple(float(v) for v in frame.camera.position))
    material_uniforms(program, frame.scene.material)
    if options.mode in LUT_MODES:
        unit = TEXTURE_UNITS["preintegrated_lut"]
        lut_texture(renderer, options.profile, options.mode, options.lut_geometry).use(location=unit)
        program.set("u_preintegrated_lut", unit)
        program.set("u_curvature_max", CONSTANT_CURVATURE_MAX)
    if options.translucency:
        unit = TEXTURE_UNITS["transmittance_lut"]
        table, d_max = transmittance_texture(renderer, options.profile)
        table.use(location=unit)
        program.set("u_transmittance_lut", unit)
        program.set("u_transmittance_max", d_max)
        program.set("u_translucency_scale", settings.translucency_scale)
        program.set("u_translucency_shrink", CONSTANT_TRANSLUCENCY_SHRINK)
    if penumbra:
        penumbra_uniforms(renderer, program, options.profile, TEXTURE_UNITS["penumbra_lut"])
    shadow_unit = TEXTURE_UNITS["shadow_map"]
    program.set("u_shadow_map", shadow_unit)
    program.set("u_shadow_bias", CONSTANT_SHADOW_BIAS)
    for index, light in enumerate(frame.scene.lights):
        program.set("u_light_radiance", tuple(float(c) * light.intensity for c in light.color))
        program.set("u_spot_cos", (math.cos(math.radians(light.cone[1])), math.cos(math.radians(light.cone[0]))))
        shadow = frame.shadows.get(index)
        if shadow is not None:
            shadow.texture.use(location=shadow_unit)
            program.set("u_shadow_texel", shadow.texel)
            program.set("u_shadow_texel_size", shadow.texel_size)
            light_shadow_uniforms(program, light, frame.centre, frame.radius)
            matrices, origin = shadow.matrices, shadow.origin
        else:
            matrices, origin = [np.eye(4)], np.asarray(light.position)
            renderer.blank_texture.use(location=shadow_unit)
        program.set("u_casts_shadow", int(shadow is not None))
        light_uniforms(program, light, matrices, origin)
        renderer.fullscreen(program)
