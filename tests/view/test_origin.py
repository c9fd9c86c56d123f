"""The viewer refuses requests other web pages make (cross-site request forgery) and does not let
stalled clients hold it: the rules, the routes, a hostile page in Chromium, and raw sockets."""

from __future__ import annotations

import json
import socket
import threading
import warnings
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest
from starlette.testclient import TestClient

from dermis.view import deadlines
from dermis.view import server as view_server
from dermis.view.origin import PAGE_HEADERS, refusal_reason

CSV = "radius_mm,r,g,b\n0.0,0.3,0.15,0.075\n0.5,0.12,0.045,0.015\n1.0,0.03,0.0075,0.0015\n3.0,0.0,0.0,0.0\n"
HOST = b"127.0.0.1:8765"


def headers(**values) -> dict:
    return {b"host": HOST, **{k.replace("_", "-").encode(): v.encode() for k, v in values.items()}}


@pytest.mark.parametrize(
    ("method", "given"),
    [
        # A no-cors fetch or a form from http://localhost:A: the same site (ports do not count), another origin.
        ("POST", {"sec_fetch_site": "same-site", "origin": "http://localhost:9999", "x_dermis_request": "1"}),
        ("POST", {"sec_fetch_site": "cross-site", "origin": "http://evil.example"}),
        # An <img> elsewhere: no Origin on a GET, but Fetch Metadata and the Referer say where it came from.
        ("GET", {"sec_fetch_site": "cross-site"}),
        ("GET", {"referer": "http://127.0.0.1:9999/page.html"}),
        ("GET", {"referer": "http://127.0.0.1:8765.evil.example/"}),  # a longer host with our prefix
        ("GET", {"origin": "http://127.0.0.1:9999"}),
        ("GET", {"origin": "null"}),  # a sandboxed frame or a file:// page
        # A same-origin POST without the page's header: only a form or a no-cors fetch sends that.
        ("POST", {"sec_fetch_site": "same-origin", "origin": "http://127.0.0.1:8765"}),
        ("POST", {}),
    ],
)
def test_requests_from_other_pages_are_refused(method, given):
    assert refusal_reason(method, headers(**given))


@pytest.mark.parametrize(
    ("method", "given"),
    [
        ("GET", {}),  # curl, a script
        ("GET", {"sec_fetch_site": "none"}),  # a URL the user typed (the kit's link opened directly)
        ("GET", {"sec_fetch_site": "same-origin", "referer": "http://127.0.0.1:8765/?mode=ssss"}),
        ("POST", {"sec_fetch_site": "same-origin", "origin": "http://127.0.0.1:8765", "x_dermis_request": "1"}),
        ("POST", {"x_dermis_request": "1"}),
    ],
)
def test_the_page_and_plain_clients_are_answered(method, given):
    assert refusal_reason(method, headers(**given)) is None


@pytest.fixture
def client():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield TestClient(view_server.create_app("sphere"), base_url="http://127.0.0.1:8765")


@pytest.mark.parametrize(
    "path", ["/api/bake?size=16", "/api/kit", "/api/scene", "/api/mesh/0/indices", "/api/upload/profile?name=p.csv"]
)
def test_every_api_route_refuses_another_origin_with_403_json(client, path):
    foreign = {"Origin": "http://localhost:9999", "Sec-Fetch-Site": "same-site", **PAGE_HEADERS}
    response = client.request("POST" if "upload" in path else "GET", path, headers=foreign, content=CSV.encode())
    assert response.status_code == 403
    assert "other web" in response.json()["error"]
    assert client.app.state.view.bakes == 0 and not client.app.state.view.profiles


def test_an_upload_without_the_page_header_changes_nothing(client):
    response = client.post("/api/upload/profile?name=p.csv", content=CSV.encode())
    assert response.status_code == 403 and "x-dermis-request" in response.json()["error"]
    assert not client.app.state.view.profiles
    answer = client.post("/api/upload/profile?name=p.csv", content=CSV.encode(), headers=PAGE_HEADERS)
    assert answer.status_code == 200 and answer.json()["id"] in client.app.state.view.profiles


def test_the_page_files_are_served_to_anyone(client):
    assert client.get("/", headers={"Sec-Fetch-Site": "cross-site"}).status_code == 200


HOSTILE_PAGE = """<!doctype html><body>
<iframe name="sink"></iframe>
<form id="form" method="POST" enctype="text/plain" target="sink" action="{viewer}/api/upload/profile?name=evil.csv">
<input name="radius_mm,r,g,b&#10;0,1,1,1&#10;1,0.5,0.4,0.3&#10;2,0,0," value="0"></form>
<script>
window.outcomes = [];
const done = (what) => window.outcomes.push(what);
document.querySelector("iframe").addEventListener("load", () => done("form"));
document.getElementById("form").submit();
fetch("{viewer}/api/upload/scene?name=evil.obj", {{method: "POST", mode: "no-cors", body: "v 0 0 0\\n"}})
  .then(() => done("fetch"), () => done("fetch"));
const image = new Image();
image.onload = image.onerror = () => done("img");
image.src = "{viewer}/api/bake?size={size}";
</script></body>"""


def _serve_page(html: str):
    """A static server on another loopback port that answers every GET with ``html``."""

    class Handler(BaseHTTPRequestHandler):
        def do_GET(self):  # noqa: N802 (the standard library's name)
            body = html.encode()
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args):
            pass

    httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    return httpd


@pytest.mark.parametrize(("hostile_host", "size"), [("localhost", 23), ("127.0.0.1", 29)])
def test_a_hostile_page_in_chromium_can_neither_upload_nor_bake(browser, own_server, hostile_host, size):
    state = own_server.state
    profiles, scenes, bakes = len(state.profiles), len(state.scenes), state.bakes
    httpd = _serve_page(HOSTILE_PAGE.format(viewer=own_server.url, size=size))
    page = browser.new_page()
    try:
        page.goto(f"http://{hostile_host}:{httpd.server_address[1]}/")
        page.wait_for_function("window.outcomes.length === 3")
    finally:
        page.close()
        httpd.shutdown()
    assert (len(state.profiles), len(state.scenes), state.bakes) == (profiles, scenes, bakes)
    # The same image from the viewer's own page does bake: the count above can move.
    own = browser.new_page()
    try:
        own.goto(f"{own_server.url}/api/scene")
        own.evaluate(
            "src => new Promise(done => { const i = new Image(); i.onload = i.onerror = done; i.src = src; })",
            f"{own_server.url}/api/bake?size={size}",
        )
    finally:
        own.close()
    assert state.bakes == bakes + 1


def _closed_within(sock: socket.socket, seconds: float) -> bool:
    """Whether the server closes ``sock`` (reads end) before ``seconds`` pass; data read is discarded."""
    sock.settimeout(seconds)
    try:
        while sock.recv(4096):
            pass
    except TimeoutError:
        return False
    return True


def test_a_connection_that_never_finishes_its_headers_is_closed(own_server, monkeypatch):
    monkeypatch.setattr(deadlines, "HEADER_SECONDS", 0.3)
    silent = socket.create_connection(("127.0.0.1", own_server.port))
    partial = socket.create_connection(("127.0.0.1", own_server.port))
    partial.sendall(b"GET /api/scene HTTP/1.1\r\nHost: 127.0.0.1\r\n")
    try:
        # Generous bounds: the deadline is 0.3 s, the wait is for the server to act at all.
        assert _closed_within(silent, 60) and _closed_within(partial, 60)
    finally:
        silent.close()
        partial.close()


def test_stalled_uploads_time_out_and_do_not_block_others(own_server, monkeypatch):
    monkeypatch.setattr(deadlines, "BODY_SECONDS", 0.5)
    stalled = []
    for _ in range(view_server.CONSTANT_UPLOADS_AT_ONCE + 1):
        sock = socket.create_connection(("127.0.0.1", own_server.port))
        sock.sendall(
            b"POST /api/upload/profile?name=slow.csv HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Dermis-Request: 1\r\n"
            b"Content-Length: 100000\r\n\r\nradius_mm"
        )
        stalled.append(sock)
    try:
        import http.client

        connection = http.client.HTTPConnection("127.0.0.1", own_server.port, timeout=60)
        connection.request("POST", "/api/upload/profile?name=quick.csv", body=CSV.encode(), headers=PAGE_HEADERS)
        response = connection.getresponse()
        assert response.status == 200, response.read()
        connection.close()
        for sock in stalled:
            sock.settimeout(60)
            answer = sock.recv(65536)
            assert answer.startswith(b"HTTP/1.1 408"), answer[:80]
            assert "did not arrive" in json.loads(answer.split(b"\r\n\r\n", 1)[1])["error"]
    finally:
        for sock in stalled:
            sock.close()
