"""The README's picture of ``dermis view``: the scanned head in ``ssss`` mode beside ``preintegrated`` in
the split view, with the controls, as headless Chromium (SwiftShader) draws it.

Starts the viewer in this process on a free loopback port, opens the page at a fixed URL and
window size, waits for the first frame, and writes the window as a PNG reduced to a 256-colour
palette (so it stays small: under about 300 KB) to ``docs/images/viewer.png``.

Run: ``.venv/bin/python scripts/screenshot_viewer.py [-o docs/images/viewer.png]``.
"""

from __future__ import annotations

import argparse
import io
import os
import threading
import time
from pathlib import Path

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
QUERY = "mode=ssss&split=preintegrated&divider=0.5&size=512"


def main() -> None:
    import uvicorn
    from PIL import Image
    from playwright.sync_api import sync_playwright

    from dermis.view.server import create_app, listen

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=Path("docs/images/viewer.png"))
    parser.add_argument("--scene", default="head")
    parser.add_argument("--query", default=QUERY, help="the page's query string (every control is one)")
    parser.add_argument("--chromium", default="/usr/bin/chromium")
    args = parser.parse_args()

    listener = listen("127.0.0.1", 0)
    server = uvicorn.Server(uvicorn.Config(create_app(args.scene), log_level="warning", access_log=False))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [listener]}, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.05)
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=args.chromium, args=CHROMIUM_FLAGS)
            page = browser.new_page(viewport={"width": 1180, "height": 700})
            page.goto(f"http://127.0.0.1:{listener.getsockname()[1]}/?{args.query}")
            page.wait_for_function(
                "window.dermisView && (window.dermisView.ready || window.dermisView.error)", timeout=600_000
            )
            error = page.evaluate("window.dermisView.error")
            if error:
                raise SystemExit(f"screenshot_viewer: the page failed: {error}")
            shot = page.screenshot()
            browser.close()
    finally:
        server.should_exit = True
        thread.join(timeout=30)
        listener.close()
    image = Image.open(io.BytesIO(shot)).convert("RGB").quantize(colors=256, dither=Image.Dither.FLOYDSTEINBERG)
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", optimize=True)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    temporary = args.output.with_name(f".{args.output.name}.tmp")
    temporary.write_bytes(buffer.getvalue())
    os.replace(temporary, args.output)
    print(f"wrote {args.output} ({len(buffer.getvalue()) / 1024:.0f} KiB)")


if __name__ == "__main__":
    main()
