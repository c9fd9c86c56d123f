"""The record every pass of a frame reads and writes, and the GPU timer around each pass.

A frame is rendered by running the passes of :mod:`dermis.render.passes` in order over one
:class:`Frame`: the scene and options, the camera matrices, the drawables, the render targets, the
shadow maps the shadow pass made, the diffuse texture the SSS pass leaves for the composite, and
the GPU time of each pass.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from dermis.profiles import Profile
from dermis.render.transforms import look_at, perspective

#: Some drivers (llvmpipe, on a process's first draws) report 2^32 - 1 ns for a query they could
#: not time.
_INVALID_QUERY_NS = 2**32 - 1


def profile_key(profile_: Profile) -> str:
    """A cache key for textures baked from a profile (its parameters, canonically ordered)."""
    return json.dumps(profile_.to_dict(), sort_keys=True)


@dataclass(frozen=True)
class RenderOptions:
    """What to render: the shading mode and its options (checked by the pipeline)."""

    mode: str
    translucency: bool
    probe: str
    lut_geometry: str
    profile: Profile


@dataclass
class Camera:
    """Camera matrices and the numbers the screen-space passes need.

    Attributes
    ----------
    position, forward : ndarray, shape (3,)
        World position (mm) and unit viewing direction.
    view, projection : ndarray, shape (4, 4)
        World -> view and view -> clip (OpenGL conventions).
    fov_y : float
        Vertical field of view, degrees.
    aspect : float
        Width / height.
    """

    position: np.ndarray
    forward: np.ndarray
    view: np.ndarray
    projection: np.ndarray
    fov_y: float
    aspect: float

    @classmethod
    def from_scene(cls, camera, width: int, height: int) -> Camera:
        position = np.asarray(camera.position, float)
        forward = np.asarray(camera.target, float) - position
        forward /= np.linalg.norm(forward)
        return cls(
            position=position,
            forward=forward,
            view=look_at(camera.position, camera.target, camera.up),
            projection=perspective(camera.fov_y, width / height, camera.near, camera.far),
            fov_y=float(camera.fov_y),
            aspect=width / height,
        )

    @property
    def tan_half_fov_y(self) -> float:
        return math.tan(math.radians(self.fov_y) / 2.0)


@dataclass
class Frame:
    """One frame in flight.

    Attributes
    ----------
    scene : Scene
    options : RenderOptions
    width, height : int
        Pixels.
    camera : Camera
    drawables : list
        :meth:`dermis.render.gpu.Renderer.scene_meshes` of the scene.
    centre, radius : ndarray (3,), float
        Bounding sphere of the drawables, mm.
    targets : dict
        :meth:`dermis.render.gpu.Renderer.targets` at this size.
    shadows : dict
        Light index -> :class:`dermis.render.passes.shadow.ShadowMap`, filled by the shadow pass.
    diffuse : moderngl.Texture or None
        The diffuse light the composite pass adds: the lighting target, or the SSS pass's output.
    timings : dict
        Pass name -> GPU ms.
    """

    scene: object
    options: RenderOptions
    width: int
    height: int
    camera: Camera
    drawables: list
    centre: np.ndarray
    radius: float
    targets: dict
    shadows: dict = field(default_factory=dict)
    diffuse: object = None
    timings: dict = field(default_factory=dict)

    @classmethod
    def start(cls, backend, scene, options: RenderOptions, width: int, height: int) -> Frame:
        """A frame of ``scene`` at ``width`` x ``height`` pixels, before any pass has run.

        Parameters
        ----------
        backend : Renderer or Recorder
            What the passes draw with: a :class:`dermis.render.gpu.Renderer`, or the web viewer's
            recorder of the same calls; it supplies the drawables, their bounds and the targets.
        scene : Scene
        options : RenderOptions
        width, height : int
            Pixels.
        """
        drawables = backend.scene_meshes(scene)
        centre, radius = backend.scene_bounds(drawables)
        return cls(
            scene=scene,
            options=options,
            width=width,
            height=height,
            camera=Camera.from_scene(scene.camera, width, height),
            drawables=drawables,
            centre=centre,
            radius=radius,
            targets=backend.targets(width, height),
        )


class timed:
    """A GL_TIME_ELAPSED query whose result is added to ``timings[name]`` (ms) on exit.

    NaN where the driver could not time the pass.
    """

    def __init__(self, ctx, timings: dict, name: str):
        self.ctx, self.timings, self.name = ctx, timings, name

    def __enter__(self):
        self.query = self.ctx.query(time=True)
        self.query.__enter__()
        return self

    def __exit__(self, *exc):
        self.query.__exit__(*exc)
        elapsed = self.query.elapsed
        value = float("nan") if elapsed >= _INVALID_QUERY_NS else elapsed / 1e6
        self.timings[self.name] = self.timings.get(self.name, 0.0) + value
        return False


def bind_gbuffer(frame: Frame, program, names=("albedo", "normal", "position", "blurred")) -> None:
    """Bind G-buffer targets to their units (:data:`dermis.shaders.codes.TEXTURE_UNITS`) and set
    the ``u_gbuffer_*`` samplers of ``program``."""
    from dermis.shaders.codes import TEXTURE_UNITS

    for name in names:
        unit = TEXTURE_UNITS[f"gbuffer_{name}"]
        frame.targets[name].use(location=unit)
        program.set(f"u_gbuffer_{name}", unit)
