"""The renderer keeps working when other OpenGL contexts come and go in the same process.

GL calls go to the thread's current context. A second standalone context (another library, a test,
an engine embedding dermis) becomes current when it is made and leaves none current when it is
released; a renderer that did not make its own context current again would then draw with objects
of a context that is not bound, which crashes the process. The check runs in a subprocess so that a
regression fails this test instead of killing the test session.
"""

import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import moderngl
    import numpy as np
    from dermis.render.pipeline import render_scene

    before = render_scene("sphere", mode="ssss", size=40).linear
    other = moderngl.create_context(standalone=True, backend="egl")
    other.texture((4, 4), 4)
    other.release()
    after = render_scene("sphere", mode="ssss", size=40).linear
    # Same program, same inputs, same context: the frame is reproduced exactly.
    assert np.array_equal(before, after), float(np.abs(before - after).max())
    assert before.max() > 0.05

    # Code that uses the shared context directly (the kit and SH shader tests do) gets it current,
    # after a frame and after another context has come and gone.
    from dermis.render.context import gl_context

    other = moderngl.create_context(standalone=True, backend="egl")
    other.release()
    ctx = gl_context()
    program = ctx.program(
        vertex_shader="#version 330\\nvoid main() { gl_Position = vec4(0.0); }",
        fragment_shader="#version 330\\nout vec4 colour; void main() { colour = vec4(1.0); }",
    )
    program.release()
    print("frames equal")
    """
)


def test_render_survives_another_context_made_and_released():
    run = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, f"exit {run.returncode}: {run.stderr[-2000:]}"
    assert "frames equal" in run.stdout
