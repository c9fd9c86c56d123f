"""The programs and the OpenGL context the tests need, all installed by ``scripts/setup.sh``.

glslangValidator (glslang-tools), chromium, node, ImageMagick's ``identify`` and ``convert``, and
Mesa's EGL with the llvmpipe rasteriser (which needs no GPU) are part of the development setup, so a
missing one is a broken setup: the test that needs it fails with a line saying what to run, instead
of skipping and hiding the breakage. Imported as ``from _tools import ...`` (``pythonpath =
["tests"]`` in pyproject.toml).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

SETUP_HINT = "run scripts/setup.sh"


def tool(name: str) -> str:
    """Absolute path of the program ``name`` on PATH.

    Parameters
    ----------
    name : str
        Executable name, e.g. ``"glslangValidator"``.

    Returns
    -------
    str
        The path ``shutil.which`` finds.

    Raises
    ------
    AssertionError
        If the program is not on PATH (the calling test fails).
    """
    path = shutil.which(name)
    assert path, f"{name} is not on PATH: {SETUP_HINT}"
    return path


def validate_glsl(path: Path) -> subprocess.CompletedProcess:
    """glslangValidator on the GLSL shader file ``path`` (the stage from its suffix: .frag, .vert).

    Parameters
    ----------
    path : Path
        The source, its ``#version`` line included.

    Returns
    -------
    subprocess.CompletedProcess
        With text ``stdout`` and ``stderr``; ``returncode`` 0 where the shader compiles.
    """
    return subprocess.run([tool("glslangValidator"), str(path)], capture_output=True, text=True, timeout=60)


def validate_hlsl(path: Path) -> subprocess.CompletedProcess:
    """glslangValidator on the HLSL fragment shader file ``path``: entry point ``main``, compiled to
    SPIR-V (written to ``path`` with the suffix .spv).

    Parameters
    ----------
    path : Path
        The source, which defines ``main``.

    Returns
    -------
    subprocess.CompletedProcess
        With text ``stdout`` and ``stderr``; ``returncode`` 0 where the shader compiles.
    """
    command = [tool("glslangValidator"), "-D", "-V", "-e", "main", "-S", "frag", "-o", str(path.with_suffix(".spv"))]
    return subprocess.run([*command, str(path)], capture_output=True, text=True, timeout=60)


def shared_gl_context():
    """The package's process-wide headless context (``dermis.render.context.gl_context``).

    Returns
    -------
    moderngl.Context
        OpenGL 3.3 core or later, through EGL; never release it.

    Raises
    ------
    AssertionError
        If no EGL context can be created.
    """
    from dermis.errors import DermisError
    from dermis.render.context import gl_context

    try:
        return gl_context()
    except DermisError as error:
        raise AssertionError(f"{error}: {SETUP_HINT}") from None


def own_gl_context():
    """A new standalone headless EGL context, made without dermis; the caller releases it.

    Returns
    -------
    moderngl.Context

    Raises
    ------
    AssertionError
        If no EGL context can be created.
    """
    import moderngl

    try:
        return moderngl.create_context(standalone=True, backend="egl")
    except Exception as error:  # moderngl raises bare Exception subclasses for every EGL failure
        raise AssertionError(f"no headless OpenGL context through EGL ({error}): {SETUP_HINT}") from None
