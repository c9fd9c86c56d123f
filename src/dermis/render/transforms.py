"""Camera and light matrices (right-handed, OpenGL clip space, column vectors, float64).

Upload with :func:`gl_bytes`, which converts to the column-major float32 layout GLSL expects.
"""

from __future__ import annotations

import math

import numpy as np


def look_at(eye, target, up) -> np.ndarray:
    """World -> view matrix (4, 4): the camera at ``eye`` looks down -z towards ``target``."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    forward = target - eye
    forward /= np.linalg.norm(forward)
    side = np.cross(forward, up)
    if np.linalg.norm(side) < 1e-9:  # up parallel to the view direction: pick another up
        side = np.cross(forward, [1.0, 0.0, 0.0] if abs(forward[0]) < 0.9 else [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    true_up = np.cross(side, forward)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = side, true_up, -forward
    view[:3, 3] = -view[:3, :3] @ eye
    return view


def perspective(fov_y_degrees: float, aspect: float, near: float, far: float) -> np.ndarray:
    """View -> clip matrix (4, 4), vertical field of view in degrees."""
    f = 1.0 / math.tan(math.radians(fov_y_degrees) / 2.0)
    matrix = np.zeros((4, 4))
    matrix[0, 0] = f / aspect
    matrix[1, 1] = f
    matrix[2, 2] = (far + near) / (near - far)
    matrix[2, 3] = 2.0 * far * near / (near - far)
    matrix[3, 2] = -1.0
    return matrix


def orthographic(half_width: float, half_height: float, near: float, far: float) -> np.ndarray:
    """View -> clip matrix (4, 4) of a centred orthographic box."""
    matrix = np.eye(4)
    matrix[0, 0] = 1.0 / half_width
    matrix[1, 1] = 1.0 / half_height
    matrix[2, 2] = -2.0 / (far - near)
    matrix[2, 3] = -(far + near) / (far - near)
    return matrix


def translation(offset) -> np.ndarray:
    """Model matrix (4, 4) that moves by ``offset`` (mm)."""
    matrix = np.eye(4)
    matrix[:3, 3] = np.asarray(offset, dtype=np.float64)
    return matrix


#: Cube-map face axes and up vectors in OpenGL order (+X, -X, +Y, -Y, +Z, -Z).
CUBE_FACES = (
    ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0)),
    ((-1.0, 0.0, 0.0), (0.0, -1.0, 0.0)),
    ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    ((0.0, -1.0, 0.0), (0.0, 0.0, -1.0)),
    ((0.0, 0.0, 1.0), (0.0, -1.0, 0.0)),
    ((0.0, 0.0, -1.0), (0.0, -1.0, 0.0)),
)


def gl_bytes(matrix) -> bytes:
    """Column-major float32 bytes of a (3, 3) or (4, 4) matrix, as GLSL ``mat3``/``mat4`` reads."""
    return np.ascontiguousarray(np.asarray(matrix, dtype=np.float64).T, dtype=np.float32).tobytes()
