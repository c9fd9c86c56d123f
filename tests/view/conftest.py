"""A live ``dermis view`` server (Uvicorn in a thread, on a free loopback port) and a headless
Chromium page factory for the viewer tests."""

from __future__ import annotations

import threading
import time

import pytest

from _tools import tool

#: Chromium without a GPU: WebGL 2 through ANGLE on SwiftShader (as the report test launches it).
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


class LiveServer:
    def __init__(self, scene: str):
        import uvicorn

        from dermis.view.server import create_app, listen, server_config

        self.app = create_app(scene)
        self.listener = listen("127.0.0.1", 0)
        self.port = self.listener.getsockname()[1]
        self.url = f"http://127.0.0.1:{self.port}"
        self.server = uvicorn.Server(server_config(self.app))
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.listener]}, daemon=True)
        self.thread.start()
        deadline = time.monotonic() + 30
        while not self.server.started:
            assert time.monotonic() < deadline, "the view server did not start"
            time.sleep(0.02)

    @property
    def state(self):
        return self.app.state.view

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=30)
        self.listener.close()


@pytest.fixture(scope="session")
def live_server():
    server = LiveServer("sphere")
    yield server
    server.stop()


@pytest.fixture(scope="module")
def own_server():
    """A live ``sphere`` server of the test module's own, for tests that change its state (uploads)."""
    server = LiveServer("sphere")
    yield server
    server.stop()


@pytest.fixture(scope="session")
def ear_server():
    """The ``ear`` scene: a shadow-casting spot light (index 0) and a directional fill."""
    server = LiveServer("ear")
    yield server
    server.stop()


@pytest.fixture(scope="session")
def shadow_server():
    """``scenes/shadow.toml``: a sphere casting a shadow on a plane under a directional light."""
    from pathlib import Path

    path = Path(__file__).parent / "scenes" / "shadow.toml"
    server = LiveServer(str(path))
    server.scene_path = path
    yield server
    server.stop()


# Module scope: Playwright's sync API runs an asyncio loop in this thread while it is open, and
# other test modules (tests/render, tests/report) open their own.
@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    chromium = tool("chromium")
    with sync_playwright() as playwright:
        instance = playwright.chromium.launch(executable_path=chromium, args=CHROMIUM_FLAGS)
        yield instance
        instance.close()


class Page:
    """A page of the viewer with every console message, page error and failed request collected."""

    def __init__(self, browser, url: str):
        self.page = browser.new_page()
        self.messages: list = []
        self.failures: list = []
        self.bake_requests: list = []
        self.page.on("console", lambda message: self.messages.append((message.type, message.text)))
        self.page.on("pageerror", lambda error: self.messages.append(("pageerror", str(error))))
        self.page.on("requestfailed", lambda request: self.failures.append(request.url))
        self.page.on("response", lambda r: r.status >= 400 and self.failures.append(f"{r.status} {r.url}"))
        self.page.on("request", lambda r: "/api/bake" in r.url and self.bake_requests.append(r.url))
        self.page.goto(url)
        self.wait("window.dermisView && (window.dermisView.ready || window.dermisView.error)")
        assert self.view("error") is None, self.view("error")

    def wait(self, condition: str, timeout_ms: int = 120_000) -> None:
        self.page.wait_for_function(condition, timeout=timeout_ms)

    def view(self, name: str):
        return self.page.evaluate(f"window.dermisView.{name}")

    def pixels(self):
        """The canvas, (H, W, 3) uint8, row 0 at the top."""
        import base64

        import numpy as np

        size = self.page.evaluate("document.getElementById('frame').width")
        text = self.page.evaluate(
            "(() => { const p = window.dermisView.replayer.pixels(); let s = '';"
            " for (let i = 0; i < p.length; i += 8192) s += String.fromCharCode(...p.subarray(i, i + 8192));"
            " return btoa(s); })()"
        )
        return np.frombuffer(base64.b64decode(text), np.uint8).reshape(size, size, 4)[..., :3].copy()

    def errors(self) -> list:
        return [m for m in self.messages if m[0] in ("error", "pageerror", "warning")]

    def close(self) -> None:
        self.page.close()


@pytest.fixture
def open_page(browser, live_server):
    pages = []

    def opener(query: str = "", server=None) -> Page:
        page = Page(browser, f"{(server or live_server).url}/{query}")
        pages.append(page)
        return page

    yield opener
    for page in pages:
        page.close()
