"""The viewer page's file side in headless Chromium: a profile or scene chosen in the page is
uploaded (docs/viewer-api.md) and shown; the exported static copy loads from a plain file server,
switches between its pre-baked profiles and disables (and says so) what would need the server.

Frames are 64 x 64 pixels (SwiftShader rasterises on the CPU).
"""

from __future__ import annotations

import math
import threading
from types import SimpleNamespace

import numpy as np
import pytest

from dermis.view.origin import PAGE_HEADERS

SIZE = 64


def _inside(frame: np.ndarray) -> np.ndarray:
    """Pixels that differ from the corner's (the background) by more than 8 levels."""
    return np.abs(frame.astype(int) - frame[0, 0].astype(int)).max(axis=-1) > 8


def _changed(a: np.ndarray, b: np.ndarray, levels: int = 2) -> int:
    return int((np.abs(a.astype(int) - b.astype(int)).max(axis=-1) > levels).sum())


def test_an_uploaded_profile_is_selected_baked_and_drawn(open_page, own_server, tmp_path):
    from dermis.profiles import GaussianSum, profile, save_profile

    page = open_page(f"?size={SIZE}&mode=preintegrated", server=own_server)
    before = page.pixels()
    base = profile("dEon2007").to_dict()
    wide = GaussianSum([v * 4 for v in base["variances_mm2"]], base["weights_rgb"], name="wide")
    path = save_profile(wide, tmp_path / "wide.json")
    page.page.locator('input[type="file"][accept=".json,.csv"]').set_input_files(str(path))
    page.wait("window.dermisView.bakesApplied === 2")
    assert page.view("state.profile").startswith("upload:")
    assert "profile=upload" in page.bake_requests[-1]
    assert _changed(before, page.pixels()) > 50  # four times the variances: a softer terminator
    label = page.page.locator(".lil-controller", has=page.page.locator(".lil-name", has_text="profile"))
    assert "wide" in label.locator("select").first.locator("option:checked").text_content()
    assert page.errors() == [] and page.failures == []


SCENE = """
[camera]
position = [0.0, 0.0, 80.0]
target = [0.0, 0.0, 0.0]
fov_y = 10.0
near = 10.0
far = 200.0

[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]

[[objects]]
mesh = "sphere"
radius = 3.0
"""


def test_an_uploaded_scene_replaces_the_shown_one(open_page, own_server, tmp_path):
    """The page reloads with the upload's id; the 3 mm sphere at 80 mm covers the disc
    perspective predicts (the started scene's is 5 mm)."""
    page = open_page(f"?size={SIZE}&mode=lambert", server=own_server)
    path = tmp_path / "small.toml"
    path.write_text(SCENE)
    page.page.locator('input[type="file"][accept=".toml,.glb,.gltf,.obj"]').set_input_files(str(path))
    page.page.wait_for_url("**scene=upload*")
    page.wait("window.dermisView && window.dermisView.ready")
    frame = page.pixels()
    radius = SIZE / 2 * math.tan(math.asin(3.0 / 80.0)) / math.tan(math.radians(5.0))
    assert _inside(frame).sum() == pytest.approx(math.pi * radius**2, rel=0.1)
    assert "scene=upload" in page.bake_requests[-1]
    assert page.errors() == [] and page.failures == []


POINT_SCENE = """
[camera]
position = [0.0, 0.0, 80.0]
target = [0.0, 0.0, 0.0]
fov_y = 10.0
near = 10.0
far = 200.0

[[lights]]
type = "point"
position = [0.0, 0.0, 60.0]
intensity = 3600.0
shadows = true

[[objects]]
mesh = "sphere"

[render]
shadow_map_size = 2048
"""


def test_a_texture_past_the_browsers_largest_is_refused_with_the_setting_to_change(browser, own_server):
    """A shadowed point light's six 2048-texel faces need a 12288-texel map: more than WebGL 2 on
    SwiftShader allows (8192). The page says which table and which setting, instead of failing
    on an incomplete framebuffer."""
    page = browser.new_page()
    try:
        page.goto(f"{own_server.url}/?size={SIZE}")
        page.wait_for_function("window.dermisView && window.dermisView.ready")
        largest = page.evaluate("window.dermisView.replayer.gl.getParameter(WebGL2RenderingContext.MAX_TEXTURE_SIZE)")
        assert largest < 6 * 2048
        answer = page.request.post(
            f"{own_server.url}/api/upload/scene?name=point.toml", data=POINT_SCENE.encode(), headers=PAGE_HEADERS
        )
        assert answer.ok, answer.text()
        page.goto(f"{own_server.url}/?size={SIZE}&scene={answer.json()['id']}")
        page.wait_for_function("window.dermisView && window.dermisView.error")
        message = page.locator("#error").text_content()
        assert f"needs 12288 x 2048 texels and this browser's WebGL 2 allows {largest}" in message
        assert "shadow_map_size" in message
    finally:
        page.close()


@pytest.fixture(scope="module")
def static_site(tmp_path_factory):
    """The sphere's static copy with two pre-baked profiles, served by Python's plain file server."""
    from functools import partial
    from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer

    from dermis.view.export import write_site

    folder = tmp_path_factory.mktemp("site") / "site"
    write_site("sphere", folder, size=SIZE, profiles=["dEon2007", "burley-ue4"])

    class Quiet(SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), partial(Quiet, directory=str(folder)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield SimpleNamespace(url=f"http://127.0.0.1:{server.server_address[1]}")
    server.shutdown()
    server.server_close()


def test_the_static_copy_switches_pre_baked_profiles_and_disables_re_bakes(open_page, static_site):
    page = open_page("?mode=preintegrated", server=static_site)
    assert page.view("isStatic") is True
    notice = page.page.locator("#static-notice")
    assert notice.is_visible() and "re-bake" in notice.text_content().lower()
    before = page.pixels()

    def control(label: str):
        return page.page.locator(".lil-controller", has=page.page.locator(".lil-name", has_text=label)).first

    for label in ("LUT geometry", "SSS width", "shadows", "translucency", "upload profile", "export kit"):
        assert "disabled" in (control(label).get_attribute("class") or ""), label
    control("profile").locator("select").first.select_option("burley-ue4")
    page.wait("window.dermisView.bakesApplied === 2")
    assert _changed(before, page.pixels()) > 50
    assert "re-bake off" in page.page.locator("#stats").text_content()
    assert page.errors() == [] and page.failures == []
