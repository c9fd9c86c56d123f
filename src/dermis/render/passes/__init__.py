"""The passes of a frame, in order; each is ``run(renderer, frame)`` over one :class:`~dermis.render.frame.Frame`.

``shadow``
    Per shadow-casting light, a map of linear light distances (:mod:`.shadow`).
``gbuffer``
    Albedo and material class, detail normal and curvature, position and linear depth, blurred
    normal (:mod:`.gbuffer`).
``lighting``
    One full-screen draw per light into the diffuse and specular targets (:mod:`.lighting`).
``indirect``
    Light probe diffuse and emitters' radiance (:mod:`.indirect`).
``sss``
    Screen-space subsurface scattering of the diffuse target, ``ssss`` and ``ssss_disk`` modes
    (:mod:`.sss`).
``composite``
    Diffuse + specular = the linear frame; exposure, tone map, sRGB = the display frame
    (:mod:`.composite`).
"""

from __future__ import annotations

from dermis.render.passes import composite, gbuffer, indirect, lighting, shadow, sss

#: (name, module) of every pass, in the order a frame runs them.
PASSES = (
    ("shadow", shadow),
    ("gbuffer", gbuffer),
    ("lighting", lighting),
    ("indirect", indirect),
    ("sss", sss),
    ("composite", composite),
)

__all__ = ["PASSES"]
