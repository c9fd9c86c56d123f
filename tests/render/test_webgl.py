"""The GLSL ES 3.00 form of every program compiles and links in a real WebGL 2 context.

glslangValidator checks the language; this checks what a WebGL 2 viewer will meet: Chromium
(headless, SwiftShader through ANGLE, launched by Playwright) compiles each assembled ES source and
links every program the renderer uses, so driver-specific rules (ANGLE's shader translator, WebGL's
extra restrictions) are exercised too. Chromium comes from scripts/setup.sh.
"""

from __future__ import annotations

import json

import pytest

from _tools import tool
from dermis.render.pipeline import MODE_SURFACES
from dermis.shaders.source import assemble, shader_names

_PROGRAMS = (
    [
        ("fullscreen.vert", "lighting.frag", {"TRANSLUCENCY": t}, {"SKIN_SURFACE": s})
        for s in sorted(set(MODE_SURFACES.values()))
        for t in (0, 1)
    ]
    + [
        ("fullscreen.vert", "lighting_indirect.frag", {"PROBE_MODE": m}, {"PROBE_SH": "common_sh.glsl" if m else ""})
        for m in (0, 1, 2)
    ]
    + [("gbuffer.vert", "gbuffer.frag", {"CURVATURE_FROM_DERIVATIVES": c}, {}) for c in (0, 1)]
    + [
        ("shadow.vert", "shadow.frag", {}, {}),
        ("fullscreen.vert", "post_sss_separable.frag", {"SSSS_SURFACE_WEIGHTS": 0}, {}),
        ("fullscreen.vert", "post_sss_separable.frag", {"SSSS_SURFACE_WEIGHTS": 1}, {}),
        ("fullscreen.vert", "post_sss_disk.frag", {}, {}),
        ("fullscreen.vert", "post_composite.frag", {}, {}),
    ]
)

_SCRIPT = """(items) => {
    const gl = document.createElement('canvas').getContext('webgl2');
    if (!gl) return [{name: 'context', log: 'no WebGL 2 context'}];
    const failures = [];
    const compile = (type, source, name) => {
        const shader = gl.createShader(type);
        gl.shaderSource(shader, source);
        gl.compileShader(shader);
        if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) failures.push({name, log: gl.getShaderInfoLog(shader)});
        return shader;
    };
    for (const item of items) {
        if (item.vertex === null) { compile(gl.FRAGMENT_SHADER, item.fragment, item.name); continue; }
        const program = gl.createProgram();
        gl.attachShader(program, compile(gl.VERTEX_SHADER, item.vertex, item.name + ' (vertex)'));
        gl.attachShader(program, compile(gl.FRAGMENT_SHADER, item.fragment, item.name + ' (fragment)'));
        gl.linkProgram(program);
        if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
            failures.push({name: item.name, log: gl.getProgramInfoLog(program)});
        }
    }
    return failures;
}"""


def _items():
    items = []
    for vertex, fragment, defines, slots in _PROGRAMS:
        items.append(
            {
                "name": f"{vertex} + {fragment} {json.dumps(defines)}",
                "vertex": assemble(vertex, "es300", defines, slots),
                "fragment": assemble(fragment, "es300", defines, slots),
            }
        )
    for name in shader_names():
        if name.endswith(".glsl"):
            items.append({"name": name, "vertex": None, "fragment": assemble(name, "es300", stub_main=True)})
    return items


@pytest.fixture(scope="module")
def compile_in_webgl2():
    """A function that compiles/links a list of items in one headless Chromium page."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=tool("chromium"),
            args=["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"],
        )
        page = browser.new_page()
        try:
            yield lambda items: page.evaluate(_SCRIPT, items)
        finally:
            browser.close()


def test_every_program_links_in_webgl2(compile_in_webgl2):
    items = _items()
    assert len(items) >= 25
    failures = compile_in_webgl2(items)
    assert not failures, "\n".join(f"{f['name']}: {f['log']}" for f in failures)


def test_webgl_check_can_fail(compile_in_webgl2):
    """A shader that is valid desktop GLSL but not ES ('texture2D', undeclared sampler) is reported."""
    broken = [
        {
            "name": "broken",
            "vertex": None,
            "fragment": "#version 300 es\nout vec4 c;\nvoid main() { c = texture2D(s, vec2(0.0)); }\n",
        }
    ]
    failures = compile_in_webgl2(broken)
    assert failures and failures[0]["name"] == "broken"
