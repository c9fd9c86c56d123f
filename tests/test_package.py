"""The package's public face: every advertised name resolves, and importing it stays light."""

import subprocess
import sys

import dermis


def test_every_public_name_resolves():
    for name in dermis.__all__:
        assert getattr(dermis, name) is not None, name


def test_import_does_not_load_the_gl_stack():
    # The numerical core must import on machines without EGL: the renderer loads only on use.
    code = "import sys, dermis; print('moderngl' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert done.stdout.strip() == "False"
