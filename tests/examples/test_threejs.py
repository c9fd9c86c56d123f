"""examples/threejs: the page a user copies renders the kit's skin shading as dermis computes it.

``dermis bake kit`` writes a kit into a temporary copy of the example, a plain ``http.server`` on
127.0.0.1 serves it, and headless Chromium (WebGL 2 on SwiftShader) renders the page with tone
mapping on and ``#include <common>`` in its fragment shader, i.e. with three.js's own ``PI`` and
``saturate`` macros in scope. The page reads back linear values from a float render target (three.js
renders into it without tone mapping) and the normal at every pixel; the frame is then evaluated on
the CPU from the kit's files at those normals: the ring LUT read bilinearly
(:func:`dermis.reference.models.sample_bilinear`), the transmittance table interpolated between
its texel centres, and the ZH transfer (:func:`dermis.bake.zh.zh_lookup` of the file's texels
times Lambert's z_l) applied to the probe's SH (:func:`dermis.sh.sh_irradiance_zonal`). Target:
at most 1e-3 absolute (linear), no console message of level warning or error, no failed request.
The pages read their float targets back through a pixel-pack buffer and a fence
(``readRenderTargetPixelsAsync``): a synchronous ``readPixels`` makes Chromium warn "GPU stall due
to ReadPixels" under load, so no warning is ignored here.
"""

from __future__ import annotations

import functools
import http.server
import shutil
import threading
from pathlib import Path

import numpy as np
import pytest

from _tools import SETUP_HINT, tool
from dermis.bake.zh import zh_lookup
from dermis.cli.main import main
from dermis.io import read_sidecar, read_texture
from dermis.reference.models import sample_bilinear
from dermis.sh import DATA_LAMBERT_ZH, sh_irradiance_zonal

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "threejs"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
SIZE = 64
TOLERANCE = 1e-3


#: A page of the test's own: three.js's MeshLambertMaterial and the kit's surface_lambert.glsl
#: under the same lights (a directional light, and a point light of decay 2 whose attenuation the
#: ShaderMaterial computes as three.js does, 1 / max(d^2, 0.01)), each into a float target. With
#: SkinLight.radiance = color * intensity * attenuation / pi the two must agree.
LAMBERT_PAGE = """<!doctype html>
<html><head><meta charset="utf-8"><link rel="icon" href="data:,">
<script type="importmap">{"imports": {"three": "./node_modules/three/build/three.module.js"}}</script>
</head><body><canvas id="c"></canvas>
<script type="module">
import * as THREE from "three";
const size = 32;
const renderer = new THREE.WebGLRenderer({canvas: document.getElementById("c")});
renderer.toneMapping = THREE.ACESFilmicToneMapping;
renderer.setClearColor(0x000000, 0);
const kit = await (await fetch("./kit/shaders/surface_lambert.glsl")).text();
const camera = new THREE.OrthographicCamera(-1.2, 1.2, 1.2, -1.2, 0.1, 100);
camera.position.set(0, 0, 10);
const geometry = new THREE.SphereGeometry(1, 64, 48);
const colour = new THREE.Color(1.0, 0.9, 0.7);
const albedo = new THREE.Color(0.8, 0.6, 0.5);
async function frame(material, light) {
  const scene = new THREE.Scene();
  scene.add(new THREE.Mesh(geometry, material));
  scene.add(light);
  if (light.target) scene.add(light.target);
  const target = new THREE.WebGLRenderTarget(size, size, {type: THREE.FloatType});
  renderer.setRenderTarget(target);
  renderer.render(scene, camera);
  renderer.setRenderTarget(null);
  // Through a pixel-pack buffer and a fence, as the example reads: no synchronous readPixels stall.
  const pixels = new Float32Array(size * size * 4);
  await renderer.readRenderTargetPixelsAsync(target, 0, 0, size, size, pixels);
  return Array.from(pixels);
}
function kitMaterial(point, light) {
  return new THREE.ShaderMaterial({
    vertexShader: `varying vec3 v_n; varying vec3 v_p;
      void main() { v_n = normalize(mat3(modelMatrix) * normal); v_p = (modelMatrix * vec4(position, 1.0)).xyz;
        gl_Position = projectionMatrix * viewMatrix * vec4(v_p, 1.0); }`,
    fragmentShader: `#include <common>
${kit}
      uniform vec3 t_colour_intensity; uniform vec3 t_light; uniform bool t_point; uniform vec3 t_albedo;
      varying vec3 v_n; varying vec3 v_p;
      void main() {
        SkinSurface s; s.normal = normalize(v_n);
        vec3 to_light = t_point ? t_light - v_p : t_light;
        float d2 = dot(to_light, to_light);
        SkinLight l; l.direction = normalize(to_light); l.shadow = 1.0; l.diffuse_shadow = vec3(1.0);
        l.radiance = t_colour_intensity * (t_point ? 1.0 / max(d2, 0.01) : 1.0) / PI;
        gl_FragColor = vec4(t_albedo * skin_diffuse(s, l), 1.0);
      }`,
    uniforms: {
      t_colour_intensity: {value: new THREE.Vector3(...colour.toArray()).multiplyScalar(light.intensity)},
      t_light: {value: light.position.clone().normalize().multiplyScalar(point ? light.position.length() : 1)},
      t_point: {value: point}, t_albedo: {value: new THREE.Vector3(...albedo.toArray())},
    },
  });
}
const result = {};
for (const point of [false, true]) {
  const make = () => point ? new THREE.PointLight(colour, 40.0, 0, 2) : new THREE.DirectionalLight(colour, 2.5);
  const light = make();
  light.position.set(1.5, 1.0, 2.0);
  const name = point ? "point" : "directional";
  result[name] = {
    three: await frame(new THREE.MeshLambertMaterial({color: albedo}), light),
    kit: await frame(kitMaterial(point, light), new THREE.Group()),
  };
}
window.lambertCheck = result;
</script></body></html>
"""


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 (the base class's signature)
        pass


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The example with a freshly baked kit in ./kit/, served on a free loopback port."""
    modules = EXAMPLE / "node_modules" / "three"
    assert modules.is_dir(), f"three.js missing: run `npm ci` in examples/threejs ({SETUP_HINT})"
    folder = tmp_path_factory.mktemp("threejs_site")
    for name in ("index.html", "main.js"):
        shutil.copy(EXAMPLE / name, folder / name)
    (folder / "lambert.html").write_text(LAMBERT_PAGE, encoding="utf-8")
    (folder / "node_modules").symlink_to(EXAMPLE / "node_modules", target_is_directory=True)
    assert main(["bake", "kit", "--size", "64x32", "-o", str(folder / "kit")]) == 0
    assert main(["bake", "kit", "--size", "64x32", "--rows", "bottom-up", "-o", str(folder / "kit-bottom-up")]) == 0
    handler = functools.partial(_QuietHandler, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield folder, f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()
    thread.join(timeout=30)


#: (kit folder, the page's loader): the KTX2 files of a kit as baked by default, and every texture
#: through EXRLoader from a --rows bottom-up kit, the two ways the kit README's three.js recipe names.
LOADERS = {"ktx2": ("kit", "ktx2"), "exr-bottom-up": ("kit-bottom-up", "exr")}


@pytest.fixture(scope="module", params=sorted(LOADERS))
def frame(site, request):
    """What the page reports: its parameters, the linear frame and the normals, and its messages."""
    from playwright.sync_api import sync_playwright

    folder, url = site
    kit, loader = LOADERS[request.param]
    messages, failures = [], []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=tool("chromium"), args=CHROMIUM_FLAGS)
        try:
            page = browser.new_page()
            page.on("console", lambda message: messages.append((message.type, message.text)))
            page.on("pageerror", lambda error: messages.append(("pageerror", str(error))))
            page.on("requestfailed", lambda request: failures.append(request.url))
            page.on("response", lambda response: response.status >= 400 and failures.append(response.url))
            page.goto(f"{url}/index.html?size={SIZE}&kit=./{kit}/&loader={loader}")
            page.wait_for_function("window.dermisExample.ready || window.dermisExample.error", timeout=120_000)
            error = page.evaluate("window.dermisExample.error")
            assert error is None, error
            parameters = page.evaluate("window.dermisExample.parameters")
            shaded = np.array(page.evaluate("window.dermisExample.readLinear(0)"), np.float64)
            normals = np.array(page.evaluate("window.dermisExample.readLinear(1)"), np.float64)
            canvas = page.evaluate("document.getElementById('frame').width")
        finally:
            browser.close()
    return {
        "kit": folder / kit,
        "suffix": ".exr" if loader == "exr" else ".ktx2",
        "parameters": parameters,
        "shaded": shaded.reshape(SIZE, SIZE, 4),
        "normals": normals.reshape(SIZE, SIZE, 4),
        "canvas": canvas,
        "messages": messages,
        "failures": failures,
    }


def _cpu_frame(kit: Path, parameters: dict, normals: np.ndarray, suffix: str = ".ktx2") -> np.ndarray:
    """The page's shading evaluated from the kit's files (LUTs in ``suffix`` files) at the page's
    normals, (N, 3). read_texture undoes a bottom-up file's row order, as its sidecar records it."""
    radius = parameters["radiusMm"]
    albedo = np.array(parameters["albedo"])
    light = parameters["light"]
    direction = np.array(light["direction"]) / np.linalg.norm(light["direction"])
    radiance = np.array(light["color"]) * light["intensity"] / np.pi  # the kit's E / pi
    curvature = 1.0 / radius
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    n_dot_l = n @ direction

    lut = read_texture(kit / f"preintegrated_ring{suffix}")
    kappa_max = read_sidecar(kit / f"preintegrated_ring{suffix}")["kappa_max_per_mm"]
    diffuse = sample_bilinear(lut, np.clip(n_dot_l, -1, 1) * 0.5 + 0.5, np.full_like(n_dot_l, curvature / kappa_max))

    table = read_texture(kit / "transmittance.exr")[0]
    d_max = read_sidecar(kit / "transmittance.exr")["max_thickness_mm"]
    centres = d_max * (np.arange(table.shape[0]) + 0.5) / table.shape[0]
    path = np.maximum(-2.0 * radius * n_dot_l, 0.0)
    transmitted = np.stack([np.interp(np.minimum(path, d_max), centres, table[:, c]) for c in range(3)], axis=-1)
    translucency = transmitted * np.clip(-n_dot_l, 0.0, 1.0)[:, None]

    # The file holds z_l / z_l(Lambert) (as the shader reads it); zh_lookup takes z_l.
    zonal = zh_lookup(read_texture(kit / f"skin_zh{suffix}") * DATA_LAMBERT_ZH[:, None, None], curvature, kappa_max)
    probe = sh_irradiance_zonal(np.array(parameters["sh"]), n, zonal) / np.pi
    return albedo * ((diffuse + translucency) * radiance + probe)


def test_page_loads_without_messages(frame):
    assert frame["canvas"] == SIZE
    noisy = [(kind, text) for kind, text in frame["messages"] if kind in ("warning", "error", "pageerror")]
    assert not noisy, noisy
    assert not frame["failures"], frame["failures"]


def test_frame_matches_the_cpu_evaluation_of_the_kit(frame):
    covered = frame["normals"][..., 3] > 0.5
    assert covered.sum() > 0.6 * SIZE * SIZE * np.pi / 4 / 1.21  # the sphere fills its circle
    expected = _cpu_frame(frame["kit"], frame["parameters"], frame["normals"][covered][:, :3], frame["suffix"])
    shaded = frame["shaded"][covered][:, :3]
    error = np.abs(shaded - expected)
    assert error.max() <= TOLERANCE, f"max |three.js - CPU| = {error.max():.3g} at {expected[error.max(-1).argmax()]}"
    # Every term is exercised: the lit side, the wrap past the terminator, the light through the
    # back (where N.L < 0 and translucency is all there is besides the probe).
    n_dot_l = frame["normals"][covered][:, :3] @ np.array(frame["parameters"]["light"]["direction"])
    assert (n_dot_l > 0.5).any() and (n_dot_l < -0.5).any()


def test_cpu_evaluation_is_sensitive_to_the_conventions(frame):
    """The comparison can fail: a flipped LUT or pi left in the light moves the frame by far more
    than the tolerance."""
    covered = frame["normals"][..., 3] > 0.5
    normals = frame["normals"][covered][:, :3]
    shaded = frame["shaded"][covered][:, :3]
    parameters = dict(frame["parameters"])
    parameters["light"] = dict(parameters["light"], intensity=parameters["light"]["intensity"] * np.pi)
    assert np.abs(shaded - _cpu_frame(frame["kit"], parameters, normals, frame["suffix"])).max() > 100 * TOLERANCE


def test_kit_lambert_is_three_js_lambert_with_the_documented_light_conversion(site):
    """SkinLight.radiance = color * intensity (times three.js's attenuation) / pi reproduces
    MeshLambertMaterial, as the shaders' headers and the README state."""
    from playwright.sync_api import sync_playwright

    _, url = site
    messages = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=tool("chromium"), args=CHROMIUM_FLAGS)
        try:
            page = browser.new_page()
            page.on("console", lambda message: messages.append((message.type, message.text)))
            page.on("pageerror", lambda error: messages.append(("pageerror", str(error))))
            page.goto(f"{url}/lambert.html")
            page.wait_for_function("window.lambertCheck !== undefined", timeout=120_000)
            result = page.evaluate("window.lambertCheck")
        finally:
            browser.close()
    assert not [m for m in messages if m[0] in ("warning", "error", "pageerror")], messages
    for light, frames in result.items():
        three = np.array(frames["three"]).reshape(-1, 4)
        kit = np.array(frames["kit"]).reshape(-1, 4)
        covered = three[:, 3] > 0.5
        assert 300 < covered.sum() < 0.9 * covered.size and three[covered, :3].max() > 0.1, light
        np.testing.assert_allclose(kit[covered, :3], three[covered, :3], rtol=1e-4, atol=1e-6, err_msg=light)


def test_page_refuses_exr_loading_of_a_top_down_kit(site):
    """EXRLoader would read a top-down kit's LUTs upside down; the page says what to change."""
    from playwright.sync_api import sync_playwright

    _, url = site
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=tool("chromium"), args=CHROMIUM_FLAGS)
        try:
            page = browser.new_page()
            page.goto(f"{url}/index.html?size={SIZE}&kit=./kit/&loader=exr")
            page.wait_for_function("window.dermisExample.ready || window.dermisExample.error", timeout=120_000)
            error = page.evaluate("window.dermisExample.error")
        finally:
            browser.close()
    assert error is not None and "--rows bottom-up" in error
