"""Shared fixtures for the renderer tests: one headless GL context and renderer per session.

Every GPU test takes the ``renderer`` fixture. Mesa's EGL and llvmpipe (installed by
scripts/setup.sh) give a context on any machine, GPU or not, so a missing one fails the tests.
"""

from __future__ import annotations

import pytest

from _tools import shared_gl_context


@pytest.fixture(scope="session")
def renderer():
    from dermis.render.pipeline import shared_renderer

    shared_gl_context()
    return shared_renderer()
