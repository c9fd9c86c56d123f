"""Shared fixtures for the renderer tests: one headless GL context and renderer per session.

Every GPU test takes the ``renderer`` fixture; it skips (with the reason) only when no EGL OpenGL
3.3 context can be created at all.
"""

from __future__ import annotations

import pytest

from dermis.errors import DermisError


@pytest.fixture(scope="session")
def renderer():
    from dermis.render.context import gl_context
    from dermis.render.pipeline import shared_renderer

    try:
        gl_context()
    except DermisError as error:
        pytest.skip(f"no OpenGL context: {error}")
    return shared_renderer()
