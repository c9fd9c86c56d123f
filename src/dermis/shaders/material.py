"""The skin material's parameters, declared once.

:data:`MATERIAL_PARAMETERS` is the single declaration (name, GLSL type, range, default, units,
meaning). The GLSL uniform block (:func:`material_uniform_block`), the validation of scene files
and of ``dermis render --set NAME=VALUE`` (:func:`material_values`) are all generated from it.

One material is shared by every skin object of a scene; an object's albedo colour and albedo map
are per object (see :mod:`dermis.render.scene`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dermis.errors import DermisError


@dataclass(frozen=True)
class MaterialParameter:
    """One uniform of the skin material."""

    name: str
    glsl_type: str  # "float" or "vec3"
    minimum: float
    maximum: float
    default: tuple[float, ...]
    units: str
    meaning: str

    @property
    def size(self) -> int:
        return 3 if self.glsl_type == "vec3" else 1


#: The skin material. Sources: roughness m = 0.3 and rho_s = 0.18 from d'Eon & Luebke (2007,
#: GPU Gems 3, ch. 14, sec. 14.3); subsurface colour (0.48, 0.41, 0.28) is UE4's separable profile
#: default SubsurfaceColor; the per-channel normal blur is Penner & Borshukov's (2011) technique,
#: with red blurred most because red scatters furthest (the values are an artistic default).
MATERIAL_PARAMETERS: tuple[MaterialParameter, ...] = (
    MaterialParameter("roughness", "float", 0.05, 1.0, (0.3,), "1", "Beckmann RMS slope m of the specular lobe"),
    MaterialParameter("specular", "float", 0.0, 1.0, (0.18,), "1", "specular intensity rho_s (Kelemen/Szirmay-Kalos)"),
    MaterialParameter(
        "subsurface_color",
        "vec3",
        0.0,
        1.0,
        (0.48, 0.41, 0.28),
        "linear RGB",
        "UE4 pre-integrated model: tint of the added transmission term",
    ),
    MaterialParameter(
        "normal_blur",
        "vec3",
        0.0,
        1.0,
        (1.0, 0.6, 0.35),
        "1",
        "t_c of N_c = normalize(mix(N_detail, N_blurred, t_c)), per channel",
    ),
    MaterialParameter(
        "bump_amplitude",
        "float",
        0.0,
        1.0,
        (0.0,),
        "mm",
        "height of the procedural pore bump (0 = none), detail normal only",
    ),
    MaterialParameter(
        "bump_frequency", "float", 0.0, 200.0, (6.0,), "rad/mm", "spatial frequency of the procedural bump"
    ),
)

_BY_NAME = {parameter.name: parameter for parameter in MATERIAL_PARAMETERS}


def material_uniform_block(language: str = "glsl") -> str:
    """Declarations of the material uniforms.

    ``language="glsl"`` gives ``uniform vec3 u_normal_blur; // ...``; ``"hlsl"`` gives globals of
    the ``$Globals`` constant buffer, ``float3 u_normal_blur; // ...``.
    """
    if language not in ("glsl", "hlsl"):
        raise DermisError(f"language must be glsl or hlsl, got {language!r}")
    lines = ["// Generated from dermis.shaders.material.MATERIAL_PARAMETERS: do not edit by hand."]
    for p in MATERIAL_PARAMETERS:
        default = ", ".join(f"{v:g}" for v in p.default)
        comment = f"// {p.meaning}; [{p.minimum:g}, {p.maximum:g}] {p.units}, default ({default})"
        if language == "glsl":
            lines.append(f"uniform {p.glsl_type} u_{p.name}; {comment}")
        else:
            lines.append(f"{'float3' if p.size == 3 else 'float'} u_{p.name}; {comment}")
    return "\n".join(lines) + "\n"


def material_values(overrides: dict | None = None) -> dict[str, tuple[float, ...]]:
    """All material values: the defaults with ``overrides`` applied and checked.

    Parameters
    ----------
    overrides : dict, optional
        Parameter name -> a number (float parameters) or three numbers (vec3 parameters).

    Returns
    -------
    dict
        Name -> tuple of 1 or 3 floats.

    Raises
    ------
    DermisError
        For an unknown name, a wrong number of components or a value out of range.
    """
    values = {p.name: p.default for p in MATERIAL_PARAMETERS}
    for name, value in (overrides or {}).items():
        if name not in _BY_NAME:
            raise DermisError(f"unknown material parameter {name!r}; use one of {', '.join(_BY_NAME)}")
        p = _BY_NAME[name]
        try:
            array = np.atleast_1d(np.asarray(value, dtype=np.float64)).reshape(-1)
        except (TypeError, ValueError):
            raise DermisError(f"material parameter {name} must be numeric, got {value!r}") from None
        if array.size == 1 and p.size == 3:
            array = np.repeat(array, 3)
        if array.size != p.size:
            raise DermisError(f"material parameter {name} takes {p.size} number(s), got {array.size}")
        if not np.all(np.isfinite(array)) or np.any(array < p.minimum) or np.any(array > p.maximum):
            raise DermisError(
                f"material parameter {name} must lie in [{p.minimum:g}, {p.maximum:g}] {p.units}, got {array.tolist()}"
            )
        values[name] = tuple(float(v) for v in array)
    return values
