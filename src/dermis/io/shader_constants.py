"""GLSL and HLSL constants generated from Python values, so that numbers are typed once.

Kernel offsets and weights, Gaussian variances, zonal-harmonic tables and small LUTs reach shaders
through these functions instead of being retyped. Every float is rounded to float32 (what the
shader holds) and printed as the shortest decimal that parses back to exactly that float32 (see
:mod:`dermis.io.float_text`), so the compiled constant equals ``numpy.float32(value)`` bit for bit.
Output is deterministic: one element per line, four-space indent, ``\\n`` line ends.

The GLSL forms (``const T NAME = ...;`` and ``const T NAME[n] = T[n](...);``) compile as GLSL 3.30
core and GLSL ES 3.00; the HLSL forms (``static const T NAME = ...;`` and
``static const T NAME[n] = { ... };``) as HLSL shader model 4 and later.

References
----------
Kessenich, Baldwin, Rost (2010), "The OpenGL Shading Language, version 3.30", sections 4.1.4
(floating-point literals), 4.1.9 (arrays), 4.3.2 (const) and 5.4.4 (array constructors).
Simpson, Kessenich (2012), "The OpenGL ES Shading Language, version 3.00", the same sections.
Microsoft, "Variable Syntax (HLSL)" (``static const`` globals and initializer lists).
"""

from __future__ import annotations

import re

import numpy as np

from dermis.errors import DermisError
from dermis.io.float_text import float32_text

#: Components per type, for each language.
GLSL_TYPES = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4, "int": 1}
HLSL_TYPES = {"float": 1, "float2": 2, "float3": 3, "float4": 4, "int": 1}

#: Largest constant array the texture exporters emit; beyond it, ship a texture instead.
MAX_ARRAY_ELEMENTS = 4096

_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# Words a constant may not be called in either language (types, qualifiers, control flow).
_RESERVED = frozenset(
    "attribute bool break bvec2 bvec3 bvec4 case cbuffer const continue default discard do double "
    "else false float float2 float3 float4 for half highp if in inout int ivec2 ivec3 ivec4 lowp "
    "main mat2 mat3 mat4 matrix mediump out precision return sampler2D static struct switch "
    "texture true uint uniform varying vec2 vec3 vec4 vector void while".split()
)


def _check_name(name: str) -> str:
    if not isinstance(name, str) or not _IDENTIFIER.match(name):
        raise DermisError(f"shader constant name {name!r} is not an identifier (letters, digits, _)")
    if name.startswith("gl_") or "__" in name or name in _RESERVED:
        raise DermisError(f"shader constant name {name!r} is reserved (gl_ prefix, '__', or a keyword); rename it")
    return name


def _components(type_: str, types: dict[str, int], language: str) -> int:
    if type_ not in types:
        raise DermisError(f"{language} type {type_!r} is not one of {', '.join(types)}")
    return types[type_]


def _values(values, width: int, *, array: bool, type_: str) -> np.ndarray:
    """``values`` as float64 of shape (n, width) (array) or (width,) (single), validated."""
    try:
        data = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise DermisError(f"{type_} constant values must be numbers") from None
    if array:
        if width == 1 and data.ndim == 1:
            data = data[:, None]
        if data.ndim != 2 or data.shape[1] != width or data.shape[0] == 0:
            raise DermisError(f"a {type_} array needs values of shape (n, {width}), not {data.shape}")
        if data.shape[0] > 65536:
            raise DermisError(f"{data.shape[0]} elements is too many for a shader constant array")
    else:
        data = data.reshape(-1)
        if data.shape != (width,):
            raise DermisError(f"a {type_} constant needs {width} value(s), not shape {np.shape(values)}")
    if not np.isfinite(data).all():
        raise DermisError(f"{type_} constant values contain NaN or infinity")
    return data


def _literal(row: np.ndarray, type_: str) -> str:
    """Text of one element: ``1.5``, ``vec3(1.0, 2.0, 3.0)`` or ``7``."""
    if type_ == "int":
        value = row[0]
        if value != np.round(value) or abs(value) > 2**31 - 1:
            raise DermisError(f"int constant value {value!r} is not a 32-bit integer")
        return str(int(value))
    parts = [float32_text(v) for v in row]
    return parts[0] if len(parts) == 1 else f"{type_}({', '.join(parts)})"


def _comment(comment: str | None) -> str:
    if comment is None:
        return ""
    return "".join(f"// {line}".rstrip() + "\n" for line in str(comment).splitlines())


def glsl_constant(name: str, value, type: str = "float", *, comment: str | None = None) -> str:
    """A GLSL ``const`` declaration.

    Parameters
    ----------
    name : str
        Identifier, e.g. ``"SSS_WIDTH_MM"``.
    value : float, int or array_like, shape (k,)
        k = 1 for float and int, 2-4 for vec2-vec4.
    type : {"float", "vec2", "vec3", "vec4", "int"}
    comment : str, optional
        Written above as ``//`` lines (units, source).

    Returns
    -------
    str
        E.g. ``"const vec3 ALBEDO = vec3(0.5, 0.25, 0.125);\\n"``.

    Examples
    --------
    >>> glsl_constant("STRENGTH", 0.1)
    'const float STRENGTH = 0.1;\\n'
    """
    width = _components(type, GLSL_TYPES, "GLSL")
    row = _values(value, width, array=False, type_=type)
    return f"{_comment(comment)}const {type} {_check_name(name)} = {_literal(row, type)};\n"


def glsl_constant_array(name: str, values, type: str = "vec4", *, comment: str | None = None) -> str:
    """A GLSL constant array with an array constructor (GLSL 3.30 core, GLSL ES 3.00).

    Parameters
    ----------
    name : str
    values : array_like, shape (n, k) or (n,) for float and int
        k components per element, as ``type`` has.
    type : {"float", "vec2", "vec3", "vec4", "int"}
    comment : str, optional

    Returns
    -------
    str
        ``const vec4 NAME[n] = vec4[n](\\n    vec4(...),\\n    ...\\n);\\n``
    """
    width = _components(type, GLSL_TYPES, "GLSL")
    rows = _values(values, width, array=True, type_=type)
    elements = ",\n".join(f"    {_literal(row, type)}" for row in rows)
    count = rows.shape[0]
    return f"{_comment(comment)}const {type} {_check_name(name)}[{count}] = {type}[{count}](\n{elements}\n);\n"


def hlsl_constant(name: str, value, type: str = "float", *, comment: str | None = None) -> str:
    """An HLSL ``static const`` declaration.

    Parameters
    ----------
    name : str
    value : float, int or array_like, shape (k,)
    type : {"float", "float2", "float3", "float4", "int"}
    comment : str, optional

    Returns
    -------
    str
        E.g. ``"static const float3 ALBEDO = float3(0.5, 0.25, 0.125);\\n"``.
    """
    width = _components(type, HLSL_TYPES, "HLSL")
    row = _values(value, width, array=False, type_=type)
    return f"{_comment(comment)}static const {type} {_check_name(name)} = {_literal(row, type)};\n"


def hlsl_constant_array(name: str, values, type: str = "float4", *, comment: str | None = None) -> str:
    """An HLSL ``static const`` array with an initializer list.

    Parameters
    ----------
    name : str
    values : array_like, shape (n, k) or (n,) for float and int
    type : {"float", "float2", "float3", "float4", "int"}
    comment : str, optional

    Returns
    -------
    str
        ``static const float4 NAME[n] = {\\n    float4(...),\\n    ...\\n};\\n``
    """
    width = _components(type, HLSL_TYPES, "HLSL")
    rows = _values(values, width, array=True, type_=type)
    elements = ",\n".join(f"    {_literal(row, type)}" for row in rows)
    return f"{_comment(comment)}static const {type} {_check_name(name)}[{rows.shape[0]}] = {{\n{elements}\n}};\n"


def constant_name_for(stem: str) -> str:
    """An upper-case identifier made from a file stem: ``"penner-lut"`` -> ``"PENNER_LUT"``."""
    name = re.sub(r"[^A-Za-z0-9]+", "_", stem).strip("_").upper()
    # A stem with no ASCII letter or digit ("-", "é") would leave "DERMIS_", whose "_WIDTH" companion is reserved.
    if not name:
        name = "DERMIS"
    elif name[0].isdigit():
        name = f"DERMIS_{name}"
    return re.sub(r"_+", "_", name)


def texture_constants(name: str, image: np.ndarray, language: str, *, comment: str | None = None) -> str:
    """A small texture as shader constants: its width, height and texels in row-major order.

    Parameters
    ----------
    name : str
        Array name; ``NAME_WIDTH`` and ``NAME_HEIGHT`` (int) are declared too.
    image : ndarray, shape (H, W, C), C in (1, 3, 4)
        Texel (row, col) becomes element ``row * W + col``.
    language : {"glsl", "hlsl"}
    comment : str, optional

    Returns
    -------
    str

    Raises
    ------
    DermisError
        If the texture has more than :data:`MAX_ARRAY_ELEMENTS` texels (write a texture file).
    """
    height, width, channels = image.shape
    if height * width > MAX_ARRAY_ELEMENTS:
        raise DermisError(
            f"a {width}x{height} texture has {height * width} texels, more than the "
            f"{MAX_ARRAY_ELEMENTS} a shader constant array should hold; write exr, ktx2 or dds instead"
        )
    flat = image.reshape(height * width, channels)
    _check_name(name)
    layout = f"texel (row, col) is element row * {name}_WIDTH + col; row 0 first"
    full_comment = layout if comment is None else f"{comment}\n{layout}"
    if language == "glsl":
        type_ = {1: "float", 3: "vec3", 4: "vec4"}[channels]
        return (
            _comment(full_comment)
            + glsl_constant(f"{name}_WIDTH", width, "int")
            + glsl_constant(f"{name}_HEIGHT", height, "int")
            + glsl_constant_array(name, flat, type_)
        )
    if language == "hlsl":
        type_ = {1: "float", 3: "float3", 4: "float4"}[channels]
        return (
            _comment(full_comment)
            + hlsl_constant(f"{name}_WIDTH", width, "int")
            + hlsl_constant(f"{name}_HEIGHT", height, "int")
            + hlsl_constant_array(name, flat, type_)
        )
    raise DermisError(f"shader language must be 'glsl' or 'hlsl', not {language!r}")
