"""Headless real-time skin renderer (moderngl, OpenGL 3.3 core through EGL).

A deferred pipeline (:mod:`dermis.render.pipeline`) draws scenes (:mod:`dermis.render.scene`,
units mm) with the GLSL shader library in ``dermis/shaders``. Public API:

- :func:`render_scene` -> :class:`RenderResult` (linear radiance, display frame, pass timings);
- :func:`compare` -> a labelled side-by-side sheet of several modes;
- :func:`write_frame` writes a result as ``.exr`` (linear) or ``.png`` (display).
"""

from dermis.render.compare import compare, write_sheet
from dermis.render.output import write_frame
from dermis.render.pipeline import MODES, PROBE_MODES, Renderer, RenderResult, render_scene
from dermis.render.scene import BUILTIN_SCENES, Scene, load_scene

__all__ = [
    "BUILTIN_SCENES",
    "MODES",
    "PROBE_MODES",
    "Renderer",
    "RenderResult",
    "Scene",
    "compare",
    "load_scene",
    "render_scene",
    "write_frame",
    "write_sheet",
]
