"""G-buffer pass: albedo and material class, detail normal and curvature, position and linear
depth, blurred normal (``shaders/gbuffer.frag``)."""

from __future__ import annotations

import numpy as np

from dermis.render.albedo import object_albedo
from dermis.render.transforms import gl_bytes
from dermis.shaders.codes import MATERIAL_CLASSES, TEXTURE_UNITS


def material_uniforms(program, material: dict) -> None:
    """The skin material's uniforms (generated from :data:`dermis.shaders.material.MATERIAL_PARAMETERS`)."""
    program.update({f"u_{name}": value[0] if len(value) == 1 else value for name, value in material.items()})


def run(renderer, frame) -> None:
    import moderngl

    ctx = renderer.ctx
    scene, camera, targets = frame.scene, frame.camera, frame.targets
    ctx.disable(moderngl.BLEND | moderngl.CULL_FACE)
    ctx.enable(moderngl.DEPTH_TEST)
    program = renderer.program(
        "gbuffer.vert", "gbuffer.frag", {"CURVATURE_FROM_DERIVATIVES": int(scene.settings.curvature == "derivatives")}
    )
    framebuffer = targets["fb_gbuffer"]
    framebuffer.use()
    framebuffer.viewport = (0, 0, frame.width, frame.height)
    framebuffer.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
    program.set("u_view_projection", gl_bytes(camera.projection @ camera.view))
    program.set("u_camera_position", tuple(float(v) for v in camera.position))
    program.set("u_camera_forward", tuple(float(v) for v in camera.forward))
    material_uniforms(program, scene.material)
    for item, (vbo, ibo, mesh), model, _ in frame.drawables:
        program.set("u_model", gl_bytes(model))
        program.set("u_normal_matrix", gl_bytes(np.linalg.inv(model[:3, :3]).T))
        program.set("u_albedo", object_albedo(item, mesh, frame.options.profile))
        program.set("u_material_class", MATERIAL_CLASSES[item.kind])
        for flag, name, image in (
            ("u_has_albedo_map", "albedo_map", mesh.surface_map),
            ("u_has_normal_map", "normal_map", mesh.normal_map),
        ):
            unit = TEXTURE_UNITS[name]
            if image is not None:
                texture = renderer.cached(("map", name, id(mesh)), lambda image=image: renderer.float_texture(image))
                texture.use(location=unit)
            else:
                renderer.blank_texture.use(location=unit)
            program.set(flag, int(image is not None))
            program.set(f"u_{name}", unit)
        # Emitters are not skin: no pore bump on them.
        bump = 0.0 if item.kind == "emitter" else scene.material["bump_amplitude"][0]
        program.set("u_bump_amplitude", bump)
        renderer.draw_mesh(program, vbo, ibo, ("in_position", "in_normal", "in_uv", "in_curvature"))
    ctx.disable(moderngl.DEPTH_TEST)
