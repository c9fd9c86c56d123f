"""Headless real-time skin renderer (moderngl, OpenGL 3.3 core through EGL).

A deferred pipeline (:mod:`dermis.render.pipeline`) draws scenes (:mod:`dermis.render.scene`,
units mm) with the GLSL shader library in ``dermis/shaders``. Public API:

- :func:`render_scene` -> :class:`RenderResult` (linear radiance, display frame, pass timings);
- :func:`compare` -> :class:`ComparisonSheet`, a labelled side-by-side sheet of several modes
  (:func:`assemble_sheet` lays out any frames with labels, :func:`write_sheet` writes a PNG);
- :func:`write_frame` writes a result as ``.exr`` (linear) or ``.png`` (display);
- :func:`load_scene` reads a built-in scene, a TOML scene file or a mesh file.
"""

from dermis.render.compare import ComparisonSheet, assemble_sheet, compare, write_sheet
from dermis.render.output import write_frame
from dermis.render.pipeline import (
    MODES,
    PROBE_MODES,
    Renderer,
    RenderResult,
    render_scene,
)
from dermis.render.scene import BUILTIN_SCENES, Scene, load_scene

__all__ = [
    "BUILTIN_SCENES",
    "ComparisonSheet",
    "MODES",
    "PROBE_MODES",
    "Renderer",
    "RenderResult",
    "Scene",
    "assemble_sheet",
    "compare",
    "load_scene",
    "render_scene",
    "write_frame",
    "write_sheet",
]
