"""Assemble GLSL sources from ``dermis/shaders`` for GLSL 330 core or GLSL ES 3.00.

Every shader file is written in the common subset of both languages. This loader adds what differs:
the ``#version`` line, default precision qualifiers for ES, and ``#define`` options. It also
resolves two kinds of include, once per file:

- ``#include "common_surface.glsl"``: a file of the shader library;
- ``#include SKIN_SURFACE``: a *slot* the caller fills with a file name or with generated text
  (``slots={"SKIN_SURFACE": "surface_lambert.glsl"}``). An unfilled slot is an error, so a typo
  never silently drops code. ``MATERIAL_UNIFORMS`` is always filled with the block generated from
  :data:`dermis.shaders.material.MATERIAL_PARAMETERS`, and ``RENDER_CODES`` with the material
  classes, light types, probe modes and texture units of :mod:`dermis.shaders.codes`.

The result is one self-contained string, suitable for moderngl, glslangValidator or a WebGL viewer.
"""

from __future__ import annotations

import re
from importlib import resources

from dermis.errors import DermisError

#: Targets and the header each gets. ES 3.00 has no default float precision in fragment shaders
#: and lowp samplers by default, so every type used by the library is declared highp.
TARGET_HEADERS = {
    "330": "#version 330 core\n",
    "es300": (
        "#version 300 es\n"
        "precision highp float;\n"
        "precision highp int;\n"
        "precision highp sampler2D;\n"
        "precision highp samplerCube;\n"
    ),
}

_INCLUDE = re.compile(r'^[ \t]*#include[ \t]+(?:"([^"]+)"|([A-Z_][A-Z0-9_]*))[ \t]*$', re.MULTILINE)


def shader_names() -> list[str]:
    """File names in the shader library (``.glsl``, ``.vert``, ``.frag``), sorted."""
    folder = resources.files("dermis").joinpath("shaders")
    return sorted(entry.name for entry in folder.iterdir() if entry.name.endswith((".glsl", ".vert", ".frag")))


def read_shader(name: str, folder: str = "") -> str:
    """Text of one library file, e.g. ``read_shader("surface_lambert.glsl")``."""
    base = resources.files("dermis").joinpath("shaders")
    path = base.joinpath(folder, name) if folder else base.joinpath(name)
    if not path.is_file():
        raise DermisError(f"no shader file {name!r} in dermis/shaders/{folder}")
    return path.read_text(encoding="utf-8")


def resolve_includes(text: str, slots: dict[str, str] | None = None, folder: str = "") -> str:
    """Replace include lines by file contents (recursively, each file once).

    Parameters
    ----------
    text : str
        Shader text.
    slots : dict, optional
        Slot name -> a library file name (ending in .glsl/.hlsl) or literal generated text.
    folder : str
        Library sub-folder to read quoted includes from (``"hlsl"`` for the HLSL port).
    """
    from dermis.shaders.codes import codes_block
    from dermis.shaders.material import material_uniform_block

    language = "hlsl" if folder == "hlsl" else "glsl"
    slots = {
        "MATERIAL_UNIFORMS": material_uniform_block(language),
        "RENDER_CODES": codes_block(language),
        **(slots or {}),
    }
    seen: set[str] = set()

    def expand(source: str) -> str:
        def replace(match: re.Match) -> str:
            file_name, slot = match.group(1), match.group(2)
            if slot is not None:
                if slot not in slots:
                    raise DermisError(f"shader slot {slot} is not filled; known slots: {sorted(slots)}")
                value = slots[slot]
                if value.endswith((".glsl", ".hlsl")) and "\n" not in value:
                    file_name = value
                else:
                    return expand(value)
            if file_name in seen:
                return ""
            seen.add(file_name)
            return expand(read_shader(file_name, folder))

        return _INCLUDE.sub(replace, source)

    return expand(text)


def assemble(
    name: str,
    target: str = "330",
    defines: dict[str, object] | None = None,
    slots: dict[str, str] | None = None,
    stub_main: bool = False,
) -> str:
    """A complete shader source for ``target`` ("330" or "es300").

    Parameters
    ----------
    name : str
        Library file name (e.g. ``"lighting.frag"``).
    defines : dict, optional
        ``#define NAME value`` lines inserted after the header (values formatted with ``str``).
    slots : dict, optional
        Fills ``#include SLOT`` lines, see :func:`resolve_includes`.
    stub_main : bool
        Append an empty ``main`` so a function library compiles on its own (used by tests).
    """
    if target not in TARGET_HEADERS:
        raise DermisError(f"unknown shader target {target!r}; use one of {', '.join(TARGET_HEADERS)}")
    lines = [TARGET_HEADERS[target]]
    for key, value in (defines or {}).items():
        lines.append(f"#define {key} {value}\n")
    body = resolve_includes(read_shader(name), slots)
    text = "".join(lines) + body
    if stub_main:
        text += "\nvoid main() {}\n"
    return text


def hlsl_names() -> list[str]:
    """File names of the HLSL port (``dermis/shaders/hlsl/*.hlsl``), sorted."""
    folder = resources.files("dermis").joinpath("shaders", "hlsl")
    return sorted(entry.name for entry in folder.iterdir() if entry.name.endswith(".hlsl"))


def assemble_hlsl(
    name: str, slots: dict[str, str] | None = None, stub_main: bool = False, defines: dict[str, object] | None = None
) -> str:
    """One self-contained HLSL source of the port (includes resolved, material globals generated).

    ``defines`` become ``#define NAME value`` lines at the top, as in :func:`assemble`. With
    ``stub_main`` a trivial pixel shader ``main`` is appended so the functions compile alone.
    """
    head = "".join(f"#define {key} {value}\n" for key, value in (defines or {}).items())
    text = head + resolve_includes(read_shader(name, "hlsl"), slots, folder="hlsl")
    if stub_main:
        text += "\nfloat4 main() : SV_Target { return float4(0.0, 0.0, 0.0, 1.0); }\n"
    return text
