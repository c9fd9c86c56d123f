"""Uploads to the view server: profiles (.json, .csv) and scenes (.toml, .glb, .gltf, .obj) sent as
the request body, parsed in memory, held in bounded stores, then usable by ``/api/bake`` and the
scene routes; oversized bodies (413), malformed files and wrong types (400), many at once.

Uploaded profiles are checked against the same file read from disk by ``dermis.profile`` (the
path every ``--profile`` option takes), uploaded meshes against the vertices the test wrote.
"""

from __future__ import annotations

import gc
import json
import threading
import warnings
import weakref
from http.client import HTTPConnection

import numpy as np
import pytest

import dermis
from _bundle import decode
from dermis.profiles import GaussianSum, save_profile
from dermis.view import server as view_server
from dermis.view.origin import PAGE_HEADERS

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient

CSV = "radius_mm,r,g,b\n0.0,0.3,0.15,0.075\n0.5,0.12,0.045,0.015\n1.0,0.03,0.0075,0.0015\n3.0,0.0,0.0,0.0\n"


@pytest.fixture
def client():
    """A fresh server per test: uploads change its state."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield TestClient(view_server.create_app("sphere"))


def upload(client, kind: str, name: str, data: bytes):
    return client.post(f"/api/upload/{kind}?name={name}", content=data, headers=PAGE_HEADERS)


def csv_table(scale: float) -> bytes:
    """A small valid table whose values scale with ``scale`` (distinct files for distinct scales)."""
    return CSV.replace("0.3,0.15,0.075", f"{0.3 * scale!r},{0.15 * scale!r},{0.075 * scale!r}").encode()


def glb_sphere(radius_m: float = 0.004, subdivisions: int = 2) -> tuple[bytes, np.ndarray]:
    import trimesh

    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius_m)
    return mesh.export(file_type="glb"), np.asarray(mesh.vertices)


def test_an_uploaded_csv_profile_bakes_what_the_same_file_on_disk_bakes(client, tmp_path):
    from dermis.render.tables import CONSTANT_CURVATURE_MAX, CONSTANT_LUT_HEIGHT, CONSTANT_LUT_WIDTH

    response = upload(client, "profile", "mine.csv", CSV.encode())
    assert response.status_code == 200, response.text
    answer = response.json()
    assert answer["id"].startswith("upload:") and answer["kind"] == "tabulated" and answer["name"] == "mine"
    assert answer["parameters"] == {}
    assert answer["profiles"][-1] == answer["id"] and "dEon2007" in answer["profiles"]
    assert answer["id"] in client.get("/api/scene").json()["profiles"]
    baked = client.get(f"/api/bake?profile={answer['id']}&size=16")
    assert baked.status_code == 200, baked.text
    _, arrays = decode(baked.content)
    (tmp_path / "mine.csv").write_text(CSV)
    from_disk = dermis.profile(tmp_path / "mine.csv")
    lut = dermis.bake_preintegrated(
        from_disk, CONSTANT_LUT_WIDTH, CONSTANT_LUT_HEIGHT, geometry="ring", kappa_max=CONSTANT_CURVATURE_MAX
    )
    np.testing.assert_allclose(arrays["lut:ring"], lut, rtol=2**-11, atol=2**-24)


def test_an_uploaded_json_profile_has_its_familys_parameters(client, tmp_path):
    path = save_profile(GaussianSum([0.01, 0.2], [[0.3, 0.2, 0.1], [0.2, 0.1, 0.05]], name="two"), tmp_path / "t.json")
    answer = upload(client, "profile", "t.json", path.read_bytes()).json()
    assert answer["kind"] == "gaussian_sum" and answer["name"] == "two"
    assert answer["parameters"] == {"variance_scale": 1.0}
    _, plain = decode(client.get(f"/api/bake?profile={answer['id']}&size=16&translucency=1").content)
    _, wide = decode(client.get(f"/api/bake?profile={answer['id']}&size=16&translucency=1&variance_scale=2").content)
    from dermis.render.tables import transmittance_table

    table, _ = transmittance_table(GaussianSum([0.02, 0.4], [[0.3, 0.2, 0.1], [0.2, 0.1, 0.05]]))
    np.testing.assert_allclose(wide["transmittance"][0], table, rtol=2**-11, atol=2**-24)
    assert np.abs(plain["transmittance"] - wide["transmittance"]).max() > 1e-3
    # Burley's d does not apply to a Gaussian sum, uploaded or not.
    assert client.get(f"/api/bake?profile={answer['id']}&burley_d=1,1,1").status_code == 400


def test_the_same_file_twice_is_one_upload(client):
    first = upload(client, "profile", "a.csv", CSV.encode()).json()
    again = upload(client, "profile", "b.csv", CSV.encode()).json()
    assert first["id"] == again["id"]
    assert again["profiles"].count(first["id"]) == 1


def test_the_profile_store_keeps_the_last_uploads_only(client):
    kept = view_server.UPLOADED_PROFILES_KEPT
    ids = [upload(client, "profile", f"p{i}.csv", csv_table(1 + i / 64)).json()["id"] for i in range(kept + 5)]
    assert len(set(ids)) == kept + 5
    held = client.get("/api/scene").json()["profiles"]
    assert [name for name in held if name.startswith("upload:")] == ids[-kept:]
    gone = client.get(f"/api/bake?profile={ids[0]}&size=16")
    assert gone.status_code == 400 and "no longer held" in gone.json()["error"]
    assert client.get(f"/api/bake?profile={ids[-1]}&size=16").status_code == 200


@pytest.mark.parametrize(
    ("name", "data", "words"),
    [
        ("bad.csv", b"radius,r,g,b\n0,1,1,1\n", "header"),
        ("bad.csv", b"radius_mm,r,g,b\n0,1,1\n", "4 numbers"),
        ("bad.csv", b"radius_mm,r,g,b\n0,1,1,x\n", "line"),
        ("bad.csv", b"radius_mm,r,g,b\n0,1\x00,1,1\n", "binary"),
        ("bad.csv", b"radius_mm,r,g,b\n0,\xff,1,1\n", "UTF-8"),
        ("bad.json", b"{not json", "malformed"),
        ("bad.json", b"[" * 200 + b"]" * 200, "nests deeper"),
        ("bad.json", b'{"kind": "nothing"}', "unknown profile kind"),
        ("bad.json", b'{"kind": "gaussian_sum", "variances_mm2": [1.0]}', "missing field"),
        ("bad.json", b'{"kind": "gaussian_sum", "variances_mm2": [-1.0], "weights_rgb": [[1, 1, 1]]}', ""),
        ("bad.png", b"\x89PNG\r\n", ".json profile or a .csv"),
        ("noextension", CSV.encode(), ".json profile or a .csv"),
    ],
)
def test_malformed_or_wrong_type_profiles_get_400(client, name, data, words):
    response = upload(client, "profile", name, data)
    assert response.status_code == 400
    assert response.headers["content-type"].startswith("application/json")
    assert words in response.json()["error"]
    assert [p for p in client.get("/api/scene").json()["profiles"] if p.startswith("upload:")] == []


@pytest.mark.parametrize(
    "query",
    ["", "?name=", "?name=a.csv&name=b.csv", "?name=a.csv&path=/etc/passwd", "?file=a.csv", "?name=" + "x" * 300],
)
def test_an_upload_needs_exactly_one_name(client, query):
    response = client.post(f"/api/upload/profile{query}", content=CSV.encode(), headers=PAGE_HEADERS)
    assert response.status_code == 400 and response.json()["error"]


def test_uploads_are_posted(client):
    assert client.get("/api/upload/profile?name=a.csv").status_code == 405
    assert client.put("/api/upload/scene?name=a.toml", content=b"").status_code == 405


@pytest.mark.parametrize(
    ("kind", "limit"),
    [("profile", view_server.PROFILE_UPLOAD_MAX_BYTES), ("scene", view_server.SCENE_UPLOAD_MAX_BYTES)],
)
def test_oversized_uploads_get_413_and_the_limit_is_exact(client, kind, limit):
    name = "big.csv" if kind == "profile" else "big.obj"
    response = upload(client, kind, name, b"#" * (limit + 1))
    assert response.status_code == 413
    assert str(limit) in response.json()["error"]
    # One byte less is read and parsed (and refused for what it holds, not for its size).
    assert upload(client, kind, name, b"#" * limit).status_code == 400
    assert client.get("/api/scene").status_code == 200


def test_an_oversized_body_without_a_length_is_cut_off(own_server):
    """Chunked transfer (no Content-Length): the limit holds while the body streams in."""

    def chunks():
        for _ in range(view_server.PROFILE_UPLOAD_MAX_BYTES // 65536 + 2):
            yield b"#" * 65536

    connection = HTTPConnection("127.0.0.1", own_server.port, timeout=60)
    connection.request(
        "POST", "/api/upload/profile?name=big.csv", body=chunks(), encode_chunked=True, headers=PAGE_HEADERS
    )
    response = connection.getresponse()
    assert response.status == 413
    assert "limited" in json.loads(response.read())["error"]
    connection.close()


def test_an_uploaded_glb_is_framed_and_its_meshes_served(client):
    data, vertices_m = glb_sphere()
    answer = upload(client, "scene", "head.glb", data).json()
    scene_id = answer["id"]
    assert scene_id.startswith("upload:")
    info = answer["scene"]
    assert info["name"] == "head" and info["meshes"] == 1
    assert info == client.get(f"/api/scene?scene={scene_id}").json()
    # glTF is in metres; the server's meshes are in mm.
    rows = np.frombuffer(client.get(f"/api/mesh/0/vertices?scene={scene_id}").content, "<f4").reshape(-1, 9)
    np.testing.assert_allclose(rows[:, :3], vertices_m * 1000.0, rtol=1e-5, atol=1e-5)
    indices = np.frombuffer(client.get(f"/api/mesh/0/indices?scene={scene_id}").content, "<u4")
    assert indices.size % 3 == 0 and indices.max() < len(rows)
    # Framed as dermis view frames a mesh file: the camera looks at the bounds' centre, the
    # bounding sphere (radius 4 mm around the origin) is the one the scene reports.
    np.testing.assert_allclose(info["camera"]["target"], 0.0, atol=1e-3)
    assert info["radius"] == pytest.approx(4.0 * np.sqrt(3), rel=0.05)
    header, _ = decode(client.get(f"/api/bake?scene={scene_id}&size=16").content)
    assert header["meshes"] == [{"vertices": len(rows), "indices": int(indices.size)}]
    # The started scene is still there without scene=.
    assert client.get("/api/scene").json()["name"] == "sphere"


def test_an_uploaded_obj_and_an_embedded_gltf_are_read(client):
    import trimesh

    mesh = trimesh.creation.box(extents=(2.0, 4.0, 6.0))
    obj = upload(client, "scene", "box.obj", mesh.export(file_type="obj").encode())
    assert obj.status_code == 200, obj.text
    rows = np.frombuffer(client.get(f"/api/mesh/0/vertices?scene={obj.json()['id']}").content, "<f4").reshape(-1, 9)
    np.testing.assert_allclose(rows[:, :3].max(axis=0) - rows[:, :3].min(axis=0), [2.0, 4.0, 6.0], rtol=1e-6)
    gltf = mesh.export(file_type="gltf", embed_buffers=True)["model.gltf"]
    assert upload(client, "scene", "box.gltf", gltf).status_code == 200


def test_a_gltf_naming_another_file_is_refused(client):
    import trimesh

    document = json.loads(trimesh.creation.box().export(file_type="gltf", embed_buffers=True)["model.gltf"])
    for uri in ("/etc/passwd", "model.bin", "../secret.bin"):
        document["buffers"][0]["uri"] = uri
        response = upload(client, "scene", "box.gltf", json.dumps(document).encode())
        assert response.status_code == 400
        assert "refers to another file" in response.json()["error"]


def test_an_uploaded_toml_scene_uses_built_in_meshes(client):
    toml = b"""
[camera]
position = [0.0, 0.0, 40.0]
[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]
[[objects]]
mesh = "sphere"
radius = 3.0
segments = 16
rings = 8
[render]
sss_width = 0.5
"""
    answer = upload(client, "scene", "small.toml", toml).json()
    info = answer["scene"]
    assert info["name"] == "small" and info["defaults"]["sss_width"] == 0.5
    rows = np.frombuffer(client.get(f"/api/mesh/0/vertices?scene={answer['id']}").content, "<f4").reshape(-1, 9)
    np.testing.assert_allclose(np.linalg.norm(rows[:, :3], axis=1), 3.0, rtol=1e-5)
    assert client.get(f"/api/bake?scene={answer['id']}&size=16&sss_width=0.5").status_code == 200


@pytest.mark.parametrize(
    ("toml", "words"),
    [
        (b'[[objects]]\nmesh = "/etc/hosts.obj"\n', "only the built-in meshes"),
        (b'[[objects]]\nmesh = "../head.glb"\n', "only the built-in meshes"),
        (b'[probe]\nenvironment = "/etc/sky.exr"\n[[objects]]\nmesh = "sphere"\n', "environment map"),
        (b'[[objects]]\nmesh = "sphere"\n' * 17, "objects"),
        (b'[[objects]]\nmesh = "sphere"\n' + b'[[lights]]\ntype = "point"\n' * 9, "lights"),
        (b"[[objects]]\nmesh = 'sphere'\nsegments = 1024\nrings = 1024\n" * 2, "vertices"),
        (b"[camera\n", "malformed"),
        (b'[[objects]]\nmesh = "sphere"\nradius = -1.0\n', "radius"),
        (b"[[lights]]\n", "objects"),
    ],
)
def test_bad_toml_scenes_get_400(client, toml, words):
    response = upload(client, "scene", "bad.toml", toml)
    assert response.status_code == 400
    assert words in response.json()["error"]
    assert client.get("/api/scene").json()["name"] == "sphere"


@pytest.mark.parametrize(
    ("name", "data", "words"),
    [
        ("x.glb", b"glTF\x02\x00\x00\x00garbage", "cannot read"),
        ("x.obj", b"v 0 0 0\nv 1 0 0\n", "no triangles"),
        ("x.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", ""),
        ("x.obj", b"v 1 2 3\nv 1 2 3\nv 1 2 3\nf 1 2 3\n", "one point"),  # no extent to frame
        ("x.png", b"\x89PNG", ".toml scene or a .glb"),
        ("x", b"[[objects]]\n", ".toml scene or a .glb"),
    ],
)
def test_bad_mesh_uploads_get_400(client, name, data, words):
    response = upload(client, "scene", name, data)
    assert response.status_code == 400
    assert words in response.json()["error"]


def test_a_mesh_over_the_vertex_limit_is_refused(client, monkeypatch):
    data, vertices = glb_sphere(subdivisions=3)
    monkeypatch.setattr(view_server, "UPLOAD_MAX_VERTICES", len(vertices) - 1)
    response = upload(client, "scene", "big.glb", data)
    assert response.status_code == 400 and "vertices" in response.json()["error"]
    monkeypatch.setattr(view_server, "UPLOAD_MAX_VERTICES", len(vertices))
    assert upload(client, "scene", "big.glb", data).status_code == 200


def test_dropped_scenes_release_their_meshes_and_bundles(client):
    """Memory does not grow with repeated uploads: past UPLOADED_SCENES_KEPT the oldest scene is
    dropped with its meshes (garbage-collected: nothing else holds them) and its bundles."""
    state = client.app.state.view
    kept = view_server.UPLOADED_SCENES_KEPT
    ids, refs = [], []
    for i in range(kept + 3):
        data, _ = glb_sphere(radius_m=0.003 + i * 1e-4, subdivisions=1)
        scene_id = upload(client, "scene", f"s{i}.glb", data).json()["id"]
        assert client.get(f"/api/bake?scene={scene_id}&size=16").status_code == 200
        ids.append(scene_id)
        refs.append(weakref.ref(state.scenes[scene_id].meshes[0]))
    assert list(state.scenes) == ids[-kept:]
    assert len(state.cache) <= view_server.CONSTANT_CACHE_ENTRIES
    assert not [key for key in state.cache if json.loads(key)[0] in ids[:3]]
    gc.collect()
    assert [ref() is None for ref in refs] == [True] * 3 + [False] * kept
    gone = client.get(f"/api/scene?scene={ids[0]}")
    assert gone.status_code == 400 and "no longer held" in gone.json()["error"]
    assert client.get(f"/api/mesh/0/vertices?scene={ids[0]}").status_code == 400


def test_unknown_scene_ids_get_400(client):
    for query in ("scene=upload:000000000000", "scene=face", "scene=a&scene=b"):
        assert client.get(f"/api/scene?{query}").status_code == 400
        assert client.get(f"/api/bake?size=16&{query}").status_code == 400


def test_many_concurrent_uploads_are_all_answered_and_the_stores_stay_bounded(own_server):
    """60 uploads at once (profiles, some malformed, a few meshes) on the live server."""
    files = []
    for i in range(60):
        if i % 10 == 3:
            files.append(("profile", "bad.csv", b"not,a,table\n", 400))
        elif i % 10 == 7:
            files.append(("scene", f"m{i}.glb", glb_sphere(radius_m=0.002 + i * 1e-5, subdivisions=1)[0], 200))
        else:
            files.append(("profile", f"p{i}.csv", csv_table(1 + i / 128), 200))
    statuses: list = [None] * len(files)

    def send(i: int) -> None:
        kind, name, data, _ = files[i]
        connection = HTTPConnection("127.0.0.1", own_server.port, timeout=300)
        connection.request("POST", f"/api/upload/{kind}?name={name}", body=data, headers=PAGE_HEADERS)
        response = connection.getresponse()
        answer = json.loads(response.read())
        statuses[i] = (response.status, "id" in answer if response.status == 200 else "error" in answer)
        connection.close()

    threads = [threading.Thread(target=send, args=(i,)) for i in range(len(files))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=600)
    assert [s[0] if s else None for s in statuses] == [f[3] for f in files]
    assert all(s[1] for s in statuses)
    state = own_server.state
    assert len(state.profiles) == view_server.UPLOADED_PROFILES_KEPT
    assert len(state.scenes) == view_server.UPLOADED_SCENES_KEPT
    connection = HTTPConnection("127.0.0.1", own_server.port, timeout=30)
    connection.request("GET", "/api/scene")
    assert connection.getresponse().status == 200


def test_profile_from_bytes_reads_what_profile_reads_from_disk(tmp_path):
    """The in-memory entry point against the path every --profile option takes."""
    from dermis.profiles.registry import profile_from_bytes

    (tmp_path / "mine.csv").write_text(CSV)
    on_disk = dermis.profile(tmp_path / "mine.csv")
    # A browser may send its fake path; only the last part names the profile.
    uploaded = profile_from_bytes(CSV.encode(), "C:\\fakepath\\mine.csv")
    assert uploaded.to_dict() == on_disk.to_dict()
    path = save_profile(GaussianSum([0.05, 0.3], [[0.3, 0.2, 0.1], [0.2, 0.1, 0.05]], name="g"), tmp_path / "g.json")
    assert profile_from_bytes(path.read_bytes(), "g.json").to_dict() == dermis.profile(path).to_dict()
    # A byte-order mark (spreadsheets write one) is dropped, as on disk.
    assert profile_from_bytes(b"\xef\xbb\xbf" + CSV.encode(), "mine.csv").to_dict() == on_disk.to_dict()
