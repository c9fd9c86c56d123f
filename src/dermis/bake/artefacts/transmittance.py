"""The transmittance table T(thickness) through a slab of skin (Jimenez et al. 2010, "Real-time
realistic skin translucency"; Christensen & Burley 2015, "Approximate reflectance profiles for
efficient subsurface scattering", for Burley profiles).

The layout, shared by the kit's ``transmittance.*``, ``dermis bake transmittance`` and the renderer
(:mod:`dermis.render.tables`): texel i at thickness d_max (i + 0.5) / texels, read at
u = thickness / d_max (:func:`transmittance_coordinate`).
"""

from __future__ import annotations

import numpy as np

from dermis.bake.artefacts.base import Artefact, Kit
from dermis.bake.transmittance import DEFAULT_MAX_THICKNESS_MM, bake_transmittance
from dermis.io import texture_axis
from dermis.io.float_text import float32_text

TRANSMITTANCE_FORMATS = ("exr-half", "png16", "json")

#: How the table is read, for sidecars and shaders.
TRANSMITTANCE_LOOKUP = "u = thickness_mm / max_thickness_mm (clamped), v = 0.5; RGB = T, linear"


def transmittance_table(profile_, texels: int, max_thickness_mm: float) -> np.ndarray:
    """T at the table's texel centres d_max (i + 0.5) / texels, shape (texels, 3), float32."""
    return bake_transmittance(profile_, texels, max_thickness_mm)


def transmittance_coordinate(thickness_mm, max_thickness_mm: float) -> np.ndarray:
    """The u at which the table holds T(thickness): thickness / d_max, clamped to [0, 1]."""
    return np.clip(np.asarray(thickness_mm, dtype=np.float64) / max_thickness_mm, 0.0, 1.0)


def transmittance_metadata(profile_, size: int, max_thickness_mm: float) -> dict:
    """Sidecar entries of a 1-D transmittance LUT (:func:`dermis.bake.transmittance.bake_transmittance`)."""
    return {
        "texture": "transmittance T(thickness) through a slab of skin (Jimenez 2010 / Christensen & Burley 2015)",
        "max_thickness_mm": float(max_thickness_mm),
        "axes": [
            texture_axis(
                "thickness", "mm", 0.5 * max_thickness_mm / size, max_thickness_mm * (1.0 - 0.5 / size), size, along="u"
            ),
        ],
        "lookup": TRANSMITTANCE_LOOKUP,
        "profile": profile_,
    }


def _bake(kit: Kit):
    lut = transmittance_table(kit.profile, kit.width, DEFAULT_MAX_THICKNESS_MM)
    meta = transmittance_metadata(kit.profile, kit.width, DEFAULT_MAX_THICKNESS_MM)
    kit.write("transmittance", lut, TRANSMITTANCE_FORMATS, meta)


def _readme(kit: Kit) -> str:
    return f"""\
TRANSMITTANCE LUT (Jimenez et al. 2010; Christensen & Burley 2015 for Burley profiles)
  transmittance.{{exr,png,json}}  {kit.width} x 1, RGB, linear: light through a slab of skin.
  Texel i holds T at thickness = {DEFAULT_MAX_THICKNESS_MM:g} (i + 0.5) / {kit.width} mm.
    GLSL: vec3 t = texture(transmittanceLut, vec2(thicknessMm / {float32_text(DEFAULT_MAX_THICKNESS_MM)}, 0.5)).rgb;
          diffuse += albedo * lightColour * t * clamp(dot(L, -N), 0.0, 1.0);
  thicknessMm from the shadow map (light-space distance of the occluder to the shrunk receiver),
  added without the shadow term (the light arrives through the occluder).
  shaders/common_translucency.{{glsl,hlsl}} read this table: bind it as u_transmittance_lut with
  u_transmittance_max = {float32_text(DEFAULT_MAX_THICKNESS_MM)}.
"""


#: The transmittance table (1-D: its one row needs no orientation).
TRANSMITTANCE = Artefact(
    "transmittance LUT",
    _bake,
    _readme,
    key="transmittance",
    stems=lambda kit: ("transmittance",),
    formats=TRANSMITTANCE_FORMATS,
    value_range="[0, 1]",
)
