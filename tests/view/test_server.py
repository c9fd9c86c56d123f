"""The view server's HTTP side: scene and mesh data, the bake bundle's layout and units, bad
parameters (400), traversal and unknown paths (404), body limits (413) and many concurrent bakes.

The bundle's textures are checked against the tables the headless renderer binds
(:mod:`dermis.render.tables`, :mod:`dermis.render.soft_shadows`), decoded independently here
(struct + NumPy's float16), to half-float precision: 2^-11 relative, the rounding of IEEE half.
"""

from __future__ import annotations

import socket
import threading
import warnings
from http.client import HTTPConnection

import numpy as np
import pytest

from _bundle import decode
from dermis.profiles import profile
from dermis.render.pipeline import MODES
from dermis.view.origin import PAGE_HEADERS

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient


@pytest.fixture(scope="module")
def client():
    from dermis.view.server import create_app

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Starlette's note about httpx's successor
        yield TestClient(create_app("sphere"))


def test_scene_lists_the_modes_profiles_and_light(client):
    scene = client.get("/api/scene").json()
    assert scene["name"] == "sphere"
    assert scene["modes"] == list(MODES)
    assert "dEon2007" in scene["profiles"]
    assert scene["lights"][0]["type"] == "directional"
    assert scene["meshes"] == 1


def test_listing_the_profiles_builds_no_skin_preset(monkeypatch):
    from dermis.profiles import REGISTRY
    from dermis.profiles.skin import PRESETS
    from dermis.view import server

    built = []
    monkeypatch.setattr(server, "_registered", lambda name: built.append(name) or profile(name))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = TestClient(server.create_app("sphere")).get("/api/scene").json()
    assert scene["profiles"] == list(REGISTRY) and set(PRESETS) <= set(scene["profiles"])
    assert not set(built) & set(PRESETS), built  # only the analytic profiles were looked at
    # What the listing says about a preset is what the built one has: a table, nothing to adjust.
    assert all(scene["profile_parameters"][name] == {} for name in PRESETS)
    assert profile(next(iter(PRESETS))).to_dict()["kind"] == "tabulated"


def test_mesh_buffers_are_float32_rows_and_uint32_triangles(client):
    vertices = np.frombuffer(client.get("/api/mesh/0/vertices").content, "<f4").reshape(-1, 9)
    indices = np.frombuffer(client.get("/api/mesh/0/indices").content, "<u4")
    assert indices.size % 3 == 0 and indices.max() < len(vertices)
    # The built-in sphere: radius 5 mm around the origin, unit normals along the position.
    radii = np.linalg.norm(vertices[:, :3], axis=1)
    np.testing.assert_allclose(radii, 5.0, rtol=1e-5)
    np.testing.assert_allclose(vertices[:, 3:6], vertices[:, :3] / radii[:, None], atol=1e-5)


def test_bundle_holds_every_mode_and_the_renderers_tables_as_half_floats(client):
    from dermis.bake.preintegrated import bake_preintegrated
    from dermis.render.tables import (
        CONSTANT_CURVATURE_MAX,
        CONSTANT_LUT_HEIGHT,
        CONSTANT_LUT_WIDTH,
        sss_tables,
        transmittance_table,
    )

    response = client.get("/api/bake?profile=jensen-skin1&lut_geometry=sphere&translucency=1&size=32")
    assert response.status_code == 200
    assert response.headers["content-type"] == "application/octet-stream"
    header, arrays = decode(response.content)
    assert set(header["modes"]) == set(MODES)
    for commands in header["modes"].values():
        assert [c[1] for c in commands if c[0] == "pass"] == [
            "shadow",
            "gbuffer",
            "lighting",
            "indirect",
            "sss",
            "composite",
        ]
        assert commands[-1][0] == "present"
    assert all(p["vertex"].startswith("#version 300 es") for p in header["programs"])
    skin = profile("jensen-skin1")
    lut = bake_preintegrated(
        skin, CONSTANT_LUT_WIDTH, CONSTANT_LUT_HEIGHT, geometry="sphere", kappa_max=CONSTANT_CURVATURE_MAX
    )
    np.testing.assert_allclose(arrays["lut:sphere"], lut, rtol=2**-11, atol=2**-24)
    table, d_max = transmittance_table(skin)
    np.testing.assert_allclose(arrays["transmittance"][0], table, rtol=2**-11, atol=2**-24)
    uniforms = {c[1]: c[2] for m in header["modes"].values() for c in m if c[0] == "uniform"}
    assert uniforms["u_transmittance_max"] == d_max
    tables = sss_tables(skin)
    assert uniforms["u_radius_max"] == pytest.approx(tables.radius_max)
    np.testing.assert_allclose(arrays["sss"][0], tables.profile, rtol=2**-11, atol=2**-24)


def test_a_profile_change_changes_the_textures_and_a_repeat_is_cached(client):
    state = client.app.state.view
    _, first = decode(client.get("/api/bake?profile=dEon2007&size=32").content)
    before = state.bakes
    _, again = decode(client.get("/api/bake?size=32&profile=dEon2007").content)
    assert state.bakes == before  # same parameters, other order: the cached bundle
    _, other = decode(client.get("/api/bake?profile=burley-ue4&size=32").content)
    assert state.bakes == before + 1
    np.testing.assert_array_equal(first["lut:ring"], again["lut:ring"])
    assert np.abs(first["lut:ring"] - other["lut:ring"]).max() > 1e-2


def test_variance_scale_and_burley_d_re_bake_the_adjusted_profile(client):
    from dermis.profiles import from_dict
    from dermis.render.tables import transmittance_table

    _, plain = decode(client.get("/api/bake?size=32&translucency=1").content)
    _, same = decode(client.get("/api/bake?size=32&translucency=1&variance_scale=1").content)
    np.testing.assert_array_equal(plain["transmittance"], same["transmittance"])
    _, wider = decode(client.get("/api/bake?size=32&translucency=1&variance_scale=2").content)
    data = profile("dEon2007").to_dict()
    data["variances_mm2"] = [2 * v for v in data["variances_mm2"]]
    table, _ = transmittance_table(from_dict(data))
    np.testing.assert_allclose(wider["transmittance"][0], table, rtol=2**-11, atol=2**-24)
    # Burley's d sets the profile's width: a larger d for every channel widens the ring LUT's
    # wrap past the terminator (N.L < 0), so more light there at the highest curvature.
    _, own = decode(client.get("/api/bake?size=32&profile=burley-hdrp").content)
    _, wide = decode(client.get("/api/bake?size=32&profile=burley-hdrp&burley_d=2,2,2").content)
    dark_side = slice(0, 256 * 45 // 100)  # N.L < -0.1
    assert (wide["lut:ring"][-1, dark_side] >= own["lut:ring"][-1, dark_side] - 1e-3).all()
    assert wide["lut:ring"][-1, dark_side].sum() > own["lut:ring"][-1, dark_side].sum() * 1.2


@pytest.mark.parametrize(
    "query",
    [
        "variance_scale=0.1",
        "variance_scale=2&profile=burley-ue4",
        "profile=jensen-skin1&burley_d=1,1,1",
        "profile=burley-ue4&burley_d=1,1",
        "profile=burley-ue4&burley_d=1,1,100",
        "profile=burley-ue4&burley_d=a,b,c",
        "profile=no-such-skin",
        "profile=../../etc/passwd",
        "lut_geometry=cube",
        "translucency=maybe",
        "probe=lambert",  # the sphere scene has no probe
        "size=0",
        "size=100000",
        "size=1e3",
        "size=-5",
        "sss_width=nan",
        "sss_width=inf",
        "sss_width=100",
        "sss_taps=13",
        "sss_kernel=gaussian",
        "curvature=fitted",
        "shadows=2",
        "sss_taps=x",
        "path=/etc/passwd",
        "profile=dEon2007&profile=burley-ue4",
        "size=" + "9" * 5000,
        "size=%EF%BC%91%EF%BC%96",  # full-width digits, which int() reads as 16
        "sss_width=0_5",  # float() reads it as 5
    ],
)
def test_bad_parameters_get_400_with_a_json_error(client, query):
    response = client.get(f"/api/bake?{query}")
    assert response.status_code == 400
    assert response.headers["content-type"].startswith("application/json")
    assert response.json()["error"]
    assert client.get("/api/scene").status_code == 200  # still serving


def test_sss_kernel_and_curvature_source_reach_the_programs(client):
    header, _ = decode(client.get("/api/bake?size=32&sss_kernel=jimenez2015&curvature=derivatives").content)
    fragments = {p["name"]: p["fragment"] for p in header["programs"]}
    assert "#define CURVATURE_FROM_DERIVATIVES 1" in fragments["gbuffer.frag"]
    ssss = [c for c in header["modes"]["ssss"] if c[0] == "program"]
    separable = [
        header["programs"][c[1]] for c in ssss if header["programs"][c[1]]["name"] == "post_sss_separable.frag"
    ]
    assert separable and all("#define SSSS_SURFACE_WEIGHTS 0" in p["fragment"] for p in separable)


def test_the_key_lights_shadow_switch_adds_the_shadow_pass(client):
    def shadow_programs(query):
        header, _ = decode(client.get(f"/api/bake?size=32&{query}").content)
        used = {c[1] for c in header["modes"]["lambert"] if c[0] == "program"}
        return [header["programs"][i]["name"] for i in used if header["programs"][i]["name"] == "shadow.frag"]

    assert shadow_programs("shadows=0") == []  # the sphere scene's light casts none
    assert shadow_programs("shadows=1") == ["shadow.frag"]


def test_request_bodies_are_limited(client):
    response = client.post("/api/bake", content=b"x" * (1 << 20), headers=PAGE_HEADERS)
    assert response.status_code == 413
    assert "limited" in response.json()["error"]


@pytest.mark.parametrize(
    "path",
    [
        "/api/mesh/1/vertices",
        "/api/mesh/x/vertices",
        "/api/mesh/0/normals",
        "/nothing",
        "/api/mesh/%E2%91%A0/vertices",  # a circled one: str.isdigit() but not int()
        "/api/mesh/%C2%B2/indices",  # a superscript two
        "/api/mesh/%D9%A0/vertices",  # an Arabic-Indic zero, which int() would read as mesh 0
    ],
)
def test_unknown_resources_are_404(client, path):
    assert client.get(path).status_code == 404


RAW_PATHS = [
    "/assets/../server.py",
    "/assets/../../../../etc/passwd",
    "/../etc/passwd",
    "/assets/%2e%2e/server.py",
    "/assets/%2E%2E/plan.py",
    "/assets/%2e%2e%2fserver.py",
    "/assets/..%2fserver.py",
    "/assets/..%5cserver.py",
    "/assets/%252e%252e/server.py",
    "/assets/.%2e/__init__.py",
    "/assets/",
    "/assets",
    "/assets/.",
    "/lib/",
    "/lib/../server.py",
    "/lib/lil-gui.js/../../server.py",
    "//etc/passwd",
]


def _raw_get(port: int, path: str) -> tuple[int, bytes]:
    """A GET with the path exactly as given (no client-side normalisation of dot segments)."""
    with socket.create_connection(("127.0.0.1", port), timeout=30) as connection:
        connection.sendall(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n".encode())
        data = b""
        while chunk := connection.recv(65536):
            data += chunk
    status = int(data.split(b" ", 2)[1])
    return status, data.split(b"\r\n\r\n", 1)[1]


@pytest.mark.parametrize("path", RAW_PATHS)
def test_traversal_and_listing_attempts_get_404(live_server, path):
    status, body = _raw_get(live_server.port, path)
    assert status == 404, path
    assert b"import" not in body and b"root:" not in body


def test_the_page_and_its_assets_are_served(live_server):
    for path, kind in (
        ("/", "text/html"),
        ("/assets/app.js", "text/javascript"),
        ("/lib/lil-gui.js", "text/javascript"),
    ):
        connection = HTTPConnection("127.0.0.1", live_server.port, timeout=30)
        connection.request("GET", path)
        response = connection.getresponse()
        assert response.status == 200, path
        assert response.getheader("content-type").startswith(kind)
        connection.close()


def test_200_concurrent_bakes_are_all_answered_and_the_server_lives(live_server):
    profiles = ["dEon2007", "burley-hdrp", "burley-ue4", "jensen-skin1", "jensen-skin2"]
    queries = [f"profile={profiles[i % 5]}&size=32&sss_width={0.5 + (i % 4) * 0.25}" for i in range(200)]
    queries[::17] = ["size=nan"] * len(queries[::17])  # some bad ones mixed in
    statuses: list = [None] * len(queries)

    def fetch(i: int) -> None:
        connection = HTTPConnection("127.0.0.1", live_server.port, timeout=300)
        connection.request("GET", f"/api/bake?{queries[i]}")
        response = connection.getresponse()
        body = response.read()
        statuses[i] = (response.status, body[:1] != b"{" if response.status == 200 else True)
        connection.close()

    threads = [threading.Thread(target=fetch, args=(i,)) for i in range(len(queries))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=600)
    expected = [400 if q == "size=nan" else 200 for q in queries]
    assert [s[0] if s else None for s in statuses] == expected
    assert all(s[1] for s in statuses)
    connection = HTTPConnection("127.0.0.1", live_server.port, timeout=30)
    connection.request("GET", "/api/scene")
    assert connection.getresponse().status == 200
    # 20 distinct good parameter sets: at most that many bakes, the rest from the bounded cache.
    from dermis.view.server import CONSTANT_CACHE_ENTRIES

    assert len(live_server.state.cache) <= CONSTANT_CACHE_ENTRIES


def test_the_kit_export_is_the_kit_bake_kit_writes(client, tmp_path):
    import io
    import zipfile

    from dermis.bake.kit import bake_kit

    response = client.get("/api/kit?profile=jensen-skin1&size=32")
    assert response.status_code == 200
    assert response.headers["content-type"] == "application/zip"
    assert 'filename="dermis-kit-jensen-skin1.zip"' in response.headers["content-disposition"]
    written = bake_kit("jensen-skin1", tmp_path / "kit")
    expected = {f"kit/{p.relative_to(tmp_path / 'kit').as_posix()}": p.read_bytes() for p in written}
    with zipfile.ZipFile(io.BytesIO(response.content)) as archive:
        names = archive.namelist()
        assert names == sorted(names) and "kit/SHA256SUMS" in names
        files = {name: archive.read(name) for name in names}
    assert set(files) == set(expected)
    # The same bytes: a kit is deterministic.
    assert [name for name in files if files[name] != expected[name]] == []
    assert client.get("/api/kit?profile=nope").status_code == 400


@pytest.mark.parametrize("width", [0.0, 0.01, 10.0])
def test_a_scene_whose_sss_width_is_outside_the_slider_still_bakes_its_default(width):
    """A scene file may set any sss_width dermis render accepts ([0, 100]); the page sends the
    scene's own value with its first bake, so the server must accept it and say so in its ranges."""
    from dermis.render.scene import load_scene
    from dermis.view.server import SSS_WIDTH_RANGE, create_app

    scene = load_scene("sphere").with_settings(sss_width=width)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        local = TestClient(create_app(scene))
    info = local.get("/api/scene").json()
    assert info["defaults"]["sss_width"] == width
    low, high = info["ranges"]["sss_width"]
    assert low <= width <= high
    assert (low, high) == (min(SSS_WIDTH_RANGE[0], width), max(SSS_WIDTH_RANGE[1], width))
    assert local.get(f"/api/bake?sss_width={width}&size=16").status_code == 200
    assert local.get(f"/api/bake?sss_width={high * 1.5 + 1}&size=16").status_code == 400


def test_a_loopback_server_answers_only_loopback_host_names():
    """DNS rebinding: a page elsewhere can make the browser call 127.0.0.1 under its own name, which
    then arrives in Host; a loopback server answers loopback names only, in JSON like every refusal."""
    from dermis.view.server import LOOPBACK_HOST_NAMES, create_app

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        local = TestClient(create_app("sphere", LOOPBACK_HOST_NAMES), base_url="http://127.0.0.1:8765")
    for host in ("127.0.0.1:8765", "localhost:1234", "LOCALHOST", "[::1]:80", "127.0.0.1"):
        assert local.get("/api/scene", headers={"host": host}).status_code == 200, host
    for host in ("evil.example", "evil.example:8765", "127.0.0.1.evil.example", "localhost.evil", "[::1", ""):
        answer = local.get("/api/scene", headers={"host": host})
        assert answer.status_code == 400, host
        assert "is not this server's name" in answer.json()["error"]
    assert local.get("/", headers={"host": "rebound.example"}).status_code == 400  # the page too


def test_the_mesh_route_refuses_unknown_parameters(client):
    answer = client.get("/api/mesh/0/vertices?colour=red")
    assert answer.status_code == 400 and "unknown parameter 'colour'" in answer.json()["error"]
    assert client.get("/api/mesh/0/vertices").status_code == 200
