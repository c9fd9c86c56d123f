"""Texture files: OpenEXR, PNG (16 and 8 bit), KTX2, DDS, .npy, JSON tables and shader constants.

Every texture is written atomically with a JSON sidecar (``<file>.json``) that says what the numbers
are: the profile, axes with units, texel-centre mapping, colour encoding, channel meaning and value
range. :func:`write_texture` and :func:`read_texture` are the round trip; :func:`write_output`
adds the JSON, GLSL and HLSL outputs of ``dermis bake --format``; :func:`list_formats` is what
the CLI offers. Shader constants for kernels and tables come from :func:`glsl_constant_array`
and friends, never from retyped numbers.

Guarantees about files (details in :mod:`dermis.io.atomic` and :mod:`dermis.io.reading`):

- No file under a final name is ever truncated: every write goes to a hidden temporary file in the
  target's folder and is renamed into place.
- A texture and its sidecar are one unit: both temporary files are complete before either is
  renamed, the renames run under an exclusive ``flock`` on the folder (concurrent writers end
  with one writer's pair) and are undone if one fails. The sidecar is renamed first and records
  the texture's size and SHA-256, so the one state a kill -9 between the renames can leave is
  refused by :func:`read_texture` and :func:`verify` as a stale pair.
- A kit folder is one unit: built aside and exchanged with the old one in one step, with a
  ``SHA256SUMS`` list that :func:`verify` (or ``sha256sum -c``) checks.
- Symbolic links are written through (the linked file and its sidecar are replaced); FIFOs,
  terminals and /dev/null are streamed to, without a sidecar; other devices, folders and sockets
  are refused. Nothing that is not a regular file is ever replaced by one.
- Input files are checked before parsing: at most 64 MiB of text, 1 GiB of binary data, 64 levels
  of JSON/TOML nesting and 8192 x 8192 declared texels, with headers checked against the file's
  length; every problem is one :class:`dermis.DermisError`.
"""

from dermis.io.formats import CLI_FORMATS, FileFormat, find_format, list_formats
from dermis.io.manifest import verify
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
    "verify",
    "write_output",
    "write_texture",
]
