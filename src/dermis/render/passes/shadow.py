"""Shadow pass: per shadow-casting light, a map of linear light distances (mm).

Orthographic for directional lights, perspective for spot lights, six faces in one texture for
point lights (``shaders/common_shadow.glsl``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dermis.render.transforms import CUBE_FACES, gl_bytes, look_at, orthographic, perspective
from dermis.shaders.codes import LIGHT_TYPES

#: Value a shadow map holds where nothing was drawn: no occluder, fully lit.
CONSTANT_SHADOW_CLEAR = 1.0e30


@dataclass
class ShadowMap:
    """One light's shadow map.

    Attributes
    ----------
    texture : moderngl.Texture
    matrices : list of ndarray (4, 4)
        World -> clip per face (one, or six for a point light).
    origin : ndarray, shape (3,)
        The ``u_light_position`` vector (a point on the near plane for a directional light).
    texel : (float, float)
        1 / texture width, 1 / texture height.
    texel_size : float
        Size of a texel, mm (directional) or mm per mm of distance (spot, point), for the bias.
    """

    texture: object
    matrices: list
    origin: np.ndarray
    texel: tuple
    texel_size: float


def light_matrices(light, centre, radius) -> tuple[list, np.ndarray]:
    """(list of world->clip matrices, the 'u_light_position' vector) for a light's shadow map."""
    axis = np.asarray(light.direction)
    if light.type == "directional":
        origin = centre - axis * (radius * 1.5)
        view = look_at(origin, origin + axis, (0.0, 1.0, 0.0))
        return [orthographic(radius, radius, 0.0, radius * 3.0) @ view], origin
    position = np.asarray(light.position)
    far = float(np.linalg.norm(position - centre)) + radius * 1.5
    near = max(far * 1e-4, 0.01)
    if light.type == "spot":
        view = look_at(position, position + axis, (0.0, 1.0, 0.0))
        return [perspective(2.0 * light.cone[1], 1.0, near, far) @ view], position
    return [
        perspective(90.0, 1.0, near, far) @ look_at(position, position + np.asarray(d), up) for d, up in CUBE_FACES
    ], position


def light_uniforms(program, light, matrices, origin) -> None:
    """Light type, position, axis and shadow-map matrices (common_shadow.glsl)."""
    padded = list(matrices) + [np.eye(4)] * (6 - len(matrices))
    program.update(
        {
            "u_light_type": LIGHT_TYPES[light.type],
            "u_light_position": tuple(float(v) for v in origin),
            "u_light_axis": tuple(float(v) for v in light.direction),
            "u_light_matrix": b"".join(gl_bytes(m) for m in padded),
        }
    )


def render_shadow(renderer, frame, index: int, light) -> ShadowMap:
    """Fill one light's shadow map."""
    size = frame.scene.settings.shadow_map_size
    matrices, origin = light_matrices(light, frame.centre, frame.radius)
    faces = len(matrices)
    texture, framebuffer = renderer.shadow_target(index, size * faces, size)
    program = renderer.program("shadow.vert", "shadow.frag")
    framebuffer.use()
    framebuffer.clear(CONSTANT_SHADOW_CLEAR, 0.0, 0.0, 1.0, depth=1.0)
    light_uniforms(program, light, matrices, origin)
    for face, matrix in enumerate(matrices):
        framebuffer.viewport = (face * size, 0, size, size)
        program.set("u_light_view_projection", gl_bytes(matrix))
        for item, (vbo, ibo, _), model, _ in frame.drawables:
            if item.kind == "emitter":
                continue
            program.set("u_model", gl_bytes(model))
            renderer.draw_mesh(program, vbo, ibo, ("in_position",))
    if light.type == "directional":
        texel_size = 2.0 * frame.radius / size
    elif light.type == "spot":
        texel_size = 2.0 * math.tan(math.radians(light.cone[1])) / size
    else:
        texel_size = 2.0 / size
    return ShadowMap(texture, matrices, origin, (1.0 / (size * faces), 1.0 / size), texel_size)


def run(renderer, frame) -> None:
    """Render every shadow-casting light's map into ``frame.shadows``."""
    import moderngl

    renderer.ctx.disable(moderngl.BLEND | moderngl.CULL_FACE)
    renderer.ctx.enable(moderngl.DEPTH_TEST)
    for index, light in enumerate(frame.scene.lights):
        if light.shadows:
            frame.shadows[index] = render_shadow(renderer, frame, index, light)
