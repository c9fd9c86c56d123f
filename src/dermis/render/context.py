"""The OpenGL context: headless, through EGL, shared by every render in the process.

moderngl opens an OpenGL 3.3 core context with ``backend="egl"``, which needs no display server:
Mesa's llvmpipe software rasteriser where there is no GPU, the GPU's own driver where there is one
(set ``EGL_PLATFORM=surfaceless`` or pick a device through the driver's usual variables).
"""

from __future__ import annotations

from functools import lru_cache

from dermis.errors import DermisError

#: Oldest OpenGL version the pipeline needs (4.1 = 410 would add nothing it uses).
CONSTANT_GL_VERSION_REQUIRED = 330


def gl_context():
    """The process's headless moderngl context (created on first call), made current.

    OpenGL calls go to the thread's current context, and another context made or released in the
    process (another library, an engine embedding dermis, a test) changes which one that is:
    drawing with this context's objects while it is not current crashes the process. Every call
    therefore makes it current again, and leaves it current.

    Returns
    -------
    moderngl.Context

    Raises
    ------
    DermisError
        If no EGL OpenGL 3.3 context can be created (no libEGL, or no driver).
    """
    ctx = _create_context()
    make_current(ctx)
    return ctx


def make_current(ctx) -> None:
    """Make a moderngl context current on this thread and leave it so (no restore on exit)."""
    # moderngl's Context.__enter__ makes the context current; its __exit__ would restore the
    # previous one, which may be a released context or none.
    ctx.__enter__()


@lru_cache(maxsize=1)
def _create_context():
    import moderngl

    try:
        ctx = moderngl.create_context(standalone=True, backend="egl", require=CONSTANT_GL_VERSION_REQUIRED)
    except Exception as error:  # moderngl raises bare Exception subclasses for every EGL failure
        raise DermisError(
            "cannot open a headless OpenGL 3.3 context through EGL "
            f"({error}); install Mesa's EGL and llvmpipe (libegl1, libgl1-mesa-dri) or a GPU driver"
        ) from None
    return ctx


def renderer_name() -> str:
    """The OpenGL renderer string, e.g. ``"llvmpipe (LLVM 15.0.6, 256 bits)"``."""
    return gl_context().info["GL_RENDERER"]


def is_software_renderer() -> bool:
    """True on a software rasteriser (llvmpipe, softpipe, SwiftShader): timings are relative only."""
    name = renderer_name().lower()
    return any(word in name for word in ("llvmpipe", "softpipe", "swiftshader"))
