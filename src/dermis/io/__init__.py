"""Texture files: OpenEXR, PNG (16 and 8 bit), KTX2, DDS, .npy, JSON tables and shader constants.

Every texture is written atomically with a JSON sidecar (``<file>.json``) that says what the numbers
are: the profile, axes with units, texel-centre mapping, colour encoding, channel meaning and value
range. :func:`write_texture` and :func:`read_texture` are the round trip; :func:`list_formats` is
what the CLI offers.
"""

from dermis.io.formats import FileFormat, find_format, list_formats
from dermis.io.sidecar import read_sidecar, sidecar_path, texture_axis
from dermis.io.srgb import srgb_decode, srgb_encode
from dermis.io.texture import read_texture, write_texture

__all__ = [
    "FileFormat",
    "find_format",
    "list_formats",
    "read_sidecar",
    "read_texture",
    "sidecar_path",
    "srgb_decode",
    "srgb_encode",
    "texture_axis",
    "write_texture",
]
