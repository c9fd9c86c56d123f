"""Texture files: OpenEXR, PNG (16 and 8 bit), KTX2, DDS, .npy, JSON tables and shader constants.

Every texture is written atomically with a JSON sidecar (``<file>.json``) that says what the numbers
are: the profile, axes with units, texel-centre mapping, colour encoding, channel meaning and value
range. :func:`write_texture` and :func:`read_texture` are the round trip; :func:`write_output`
adds the JSON, GLSL and HLSL outputs of ``dermis bake --format``; :func:`list_formats` is what
the CLI offers. Shader constants for kernels and tables come from :func:`glsl_constant_array`
and friends, never from retyped numbers.
"""

from dermis.io.formats import CLI_FORMATS, FileFormat, find_format, list_formats
from dermis.io.shader_constants import (
    glsl_constant,
    glsl_constant_array,
    hlsl_constant,
    hlsl_constant_array,
)
from dermis.io.sidecar import read_sidecar, sidecar_path, texture_axis
from dermis.io.srgb import srgb_decode, srgb_encode
from dermis.io.texture import read_texture, write_output, write_texture

__all__ = [
    "CLI_FORMATS",
    "FileFormat",
    "find_format",
    "glsl_constant",
    "glsl_constant_array",
    "hlsl_constant",
    "hlsl_constant_array",
    "list_formats",
    "read_sidecar",
    "read_texture",
    "sidecar_path",
    "srgb_decode",
    "srgb_encode",
    "texture_axis",
    "write_output",
    "write_texture",
]
