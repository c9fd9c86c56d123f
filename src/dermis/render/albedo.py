"""The albedo a scene object is drawn with: one rule for every mode, the viewer and the report.

A profile that carries a colour sets the albedo of the skin it shades. A *normalised* profile
(total diffuse reflectance A = 1 in every channel: d'Eon's Gaussians, Burley's HDRP shape) is a
shape only, so the object's own ``albedo`` (or its albedo map) is the colour. A profile with a
physical A < 1 (the skin presets and every ``dermis profile skin`` output, a dipole from physical
coefficients, Burley's UE4 colour, a measured table) is a colour as well as a shape, and A becomes
the albedo of every ``kind = "skin"`` object without an albedo map: ``dermis render sphere
--profile fitzpatrick-6`` is dark skin. An object keeps its own ``albedo`` against such a profile
with ``albedo_from_profile = false`` in the scene (the renderer then says nothing more: the scene
said so).
"""

from __future__ import annotations

import numpy as np

#: How far from 1 a total reflectance may be and still count as normalised (a shape, no colour).
CONSTANT_NORMALISED_TOLERANCE = 1e-6


def profile_colour(profile_) -> tuple | None:
    """A profile's total reflectance as a linear Rec. 709 albedo, or None for a normalised one."""
    total = np.asarray(profile_.total_reflectance(), dtype=np.float64)
    if np.all(np.abs(total - 1.0) <= CONSTANT_NORMALISED_TOLERANCE):
        return None
    return tuple(float(v) for v in total)


def object_albedo(item, mesh, profile_) -> tuple:
    """The ``u_albedo`` of one object's mesh: the profile's colour on skin without an albedo map
    (see the module notes), else the object's own albedo (an emitter's radiance)."""
    if item.kind != "skin" or not item.albedo_from_profile or mesh.albedo_map is not None:
        return tuple(float(v) for v in item.albedo)
    colour = profile_colour(profile_)
    return tuple(float(v) for v in item.albedo) if colour is None else colour
