"""The shipped face: MediaPipe's canonical model subdivided, smoothed and in mm; its licence; the
built-in ``face`` scene."""

from __future__ import annotations

import numpy as np
import pytest

from dermis.render.face import FACE_LICENSE, FACE_NOTICE, face_data_file, face_mesh
from dermis.render.pipeline import MODES
from dermis.render.scene import load_scene


@pytest.fixture(scope="module")
def face():
    return face_mesh()


def test_face_is_in_millimetres_with_a_face_s_size(face):
    low, high = face.bounds
    width, height, depth = high - low
    # The canonical model is 15.5 cm wide and 17.7 cm tall (its notice); smoothing shrinks it a little.
    assert 145.0 < width < 160.0
    assert 165.0 < height < 182.0
    assert 80.0 < depth < 110.0
    assert abs(low[0] + high[0]) < 1e-3, "symmetric about the midline x = 0"
    assert face.positions.shape[0] > 7000 and face.indices.shape[0] > 14000


def test_face_triangles_are_a_consistently_wound_manifold_open_only_at_the_back(face):
    triangles = face.indices.astype(np.int64)
    n = face.positions.shape[0]
    assert triangles.min() >= 0 and triangles.max() < n
    assert np.unique(triangles).size == n, "every vertex is used"
    p = face.positions[triangles].astype(np.float64)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    assert area.min() > 1e-4, "no degenerate triangles (mm^2)"
    directed = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    assert np.unique(directed, axis=0).shape[0] == directed.shape[0], "each directed edge once: consistent winding"
    undirected, uses = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert uses.max() == 2, "manifold: an edge borders at most two triangles"
    boundary = undirected[uses == 1]
    # One boundary loop (behind the face): every boundary vertex has two boundary edges, and the
    # loop lies behind the nose tip.
    assert np.all(np.bincount(boundary.ravel())[np.unique(boundary)] == 2)
    assert face.positions[np.unique(boundary), 2].max() < face.positions[:, 2].max() - 25.0


def test_face_normals_point_outwards_towards_plus_z(face):
    p = face.positions[face.indices].astype(np.float64)
    normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    agrees = np.einsum("ij,ij->i", normals, face.normals[face.indices].sum(axis=1))
    assert np.mean(agrees > 0) > 0.999, "counter-clockwise winding agrees with the vertex normals"
    tip = int(np.argmax(face.positions[:, 2]))
    assert face.normals[tip, 2] > 0.9, "the nose tip faces the viewer"
    assert np.sum(normals[:, 2]) > 0.5 * np.sum(np.linalg.norm(normals, axis=1)), "the face looks along +Z"


def _front_vertex(face, x, y):
    """The vertex nearest the viewer above (x, y), mm."""
    near = np.linalg.norm(face.positions[:, :2] - [x, y], axis=1) < 6.0
    candidates = np.flatnonzero(near)
    return candidates[np.argmax(face.positions[candidates, 2])]


def test_face_curvature_is_high_on_the_nose_tip_and_low_on_the_cheeks(face):
    tip = int(np.argmax(face.positions[:, 2]))
    cheeks = [_front_vertex(face, x, -25.0) for x in (-40.0, 40.0)]
    # A nose tip is rounded with a radius of about 5-12 mm; cheeks are nearly flat (radius > 30 mm).
    assert 1 / 15.0 < face.curvature[tip] < 1 / 4.0
    for cheek in cheeks:
        assert face.curvature[cheek] < 1 / 30.0
    assert face.curvature[cheeks[0]] == pytest.approx(face.curvature[cheeks[1]], rel=1e-3), "left-right symmetric"
    assert np.median(face.curvature) < 0.06


def _base_obj():
    """(positions (n, 3) cm, triangles (m, 3)) of the packaged OBJ, read here without trimesh."""
    points, triangles = [], []
    for line in face_data_file().read_text(encoding="utf-8").splitlines():
        fields = line.split()
        if fields and fields[0] == "v":
            points.append([float(value) for value in fields[1:4]])
        elif fields and fields[0] == "f":
            triangles.append([int(corner.split("/")[0]) - 1 for corner in fields[1:]])
    return np.asarray(points), np.asarray(triangles, dtype=np.int64)


def _edges_and_boundary_loops(triangles):
    """(undirected edge count, number of boundary loops) of a triangle list."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    directed = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    undirected, uses = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    boundary = undirected[uses == 1]
    on_loop, local = np.unique(boundary, return_inverse=True)
    local = local.reshape(-1, 2)
    graph = coo_matrix((np.ones(len(local)), (local[:, 0], local[:, 1])), shape=(len(on_loop),) * 2)
    return len(undirected), connected_components(graph, directed=False)[0]


def test_subdivision_keeps_the_base_mesh_s_topology(face):
    points, triangles = _base_obj()
    v0, f0 = len(points), len(triangles)
    e0, loops0 = _edges_and_boundary_loops(triangles)
    # One Loop step adds a vertex per edge, splits each edge in two and adds three edges per
    # triangle, and splits each triangle in four.
    v1, e1, f1 = v0 + e0, 2 * e0 + 3 * f0, 4 * f0
    v2, e2, f2 = v1 + e1, 2 * e1 + 3 * f1, 4 * f1
    fine = face.indices.astype(np.int64)
    edges, loops = _edges_and_boundary_loops(fine)
    assert (len(face.positions), edges, len(fine)) == (v2, e2, f2) == (7257, 21624, 14368)
    assert v2 - e2 + f2 == v0 - e0 + f0 == 1, "Euler characteristic of a disk, kept"
    assert loops == loops0 == 1, "one boundary loop, behind the face"
    # The UVs went through the same stencils as the positions: no triangle flips over in UV space.
    uv = face.uvs[fine].astype(np.float64)
    uv_area = (uv[:, 1, 0] - uv[:, 0, 0]) * (uv[:, 2, 1] - uv[:, 0, 1]) - (uv[:, 1, 1] - uv[:, 0, 1]) * (
        uv[:, 2, 0] - uv[:, 0, 0]
    )
    assert np.all(uv_area > 0) and face.uvs.min() >= 0.0 and face.uvs.max() <= 1.0


def test_subdivision_and_smoothing_keep_the_face_s_size(face):
    points, triangles = _base_obj()
    points = points * 10.0  # cm -> mm
    base_extent = np.ptp(points, axis=0)
    extent = np.ptp(face.positions.astype(np.float64), axis=0)
    # Loop's stencils average (the limit surface lies inside the control mesh) and Taubin's mu
    # step undoes most of its lambda step's shrinkage: measured 0.8 %, 1.1 % and 2.4 %.
    assert np.all(extent < base_extent)
    assert np.all(extent > 0.97 * base_extent), (extent, base_extent)

    def area(p, t):
        q = p[t]
        return 0.5 * np.linalg.norm(np.cross(q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]), axis=1).sum()

    assert area(face.positions.astype(np.float64), face.indices.astype(np.int64)) > 0.95 * area(points, triangles)


def test_face_is_mirror_symmetric_about_x_0_rim_included(face):
    from scipy.spatial import cKDTree

    # The base mesh is symmetric, and so is every step, as long as each vertex averages all its
    # neighbours (a one-sided Laplacian on the open rim drags it along itself by 2 mm).
    positions = face.positions.astype(np.float64)
    distance, mirror = cKDTree(positions).query(positions * [-1.0, 1.0, 1.0])
    assert distance.max() < 1e-3
    np.testing.assert_allclose(face.normals[mirror] * [-1.0, 1.0, 1.0], face.normals, atol=1e-4)
    np.testing.assert_allclose(face.curvature[mirror], face.curvature, rtol=1e-3, atol=1e-6)


def test_face_vertex_normals_are_area_weighted_face_normals(face):
    triangles = face.indices.astype(np.int64)
    p = face.positions[triangles].astype(np.float64)
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])  # twice the area times the unit normal
    summed = np.zeros((len(face.positions), 3))
    for corner in range(3):
        np.add.at(summed, triangles[:, corner], cross)
    expected = summed / np.linalg.norm(summed, axis=1, keepdims=True)
    np.testing.assert_allclose(face.normals, expected, atol=1e-5)
    np.testing.assert_allclose(np.linalg.norm(face.normals, axis=1), 1.0, atol=1e-6)


def test_the_licence_and_notice_ship_beside_the_mesh():
    licence = face_data_file(FACE_LICENSE).read_text(encoding="utf-8")
    notice = face_data_file(FACE_NOTICE).read_text(encoding="utf-8")
    assert "Apache License" in licence and "Version 2.0" in licence
    assert "MediaPipe" in notice and "Copyright 2020 The MediaPipe Authors" in notice
    assert "LICENSE-Apache-2.0.txt" in notice


def test_face_scene_has_a_shadowed_key_spot_a_rim_and_a_probe():
    scene = load_scene("face")
    assert scene.objects[0].mesh == "face"
    key = scene.lights[0]
    assert key.type == "spot" and key.shadows and key.radius > 0
    # The key reaches the face (inside its cone) and the camera looks at the face.
    to_face = -np.asarray(key.position) / np.linalg.norm(key.position)
    assert np.degrees(np.arccos(np.dot(to_face, key.direction))) < key.cone[0]
    rim = scene.lights[1]
    assert rim.direction[2] > 0.5, "the rim light shines from behind the head"
    assert scene.probe is not None and scene.probe.sh is not None


@pytest.mark.parametrize("mode", MODES)
def test_face_renders_in_every_mode(renderer, mode):
    from dermis.profiles import profile
    from dermis.render.pipeline import render

    result = render(renderer, load_scene("face"), mode, False, "skin-zh", 48, profile("dEon2007"), aovs=True)
    skin = np.abs(result.aovs["albedo"][..., 3] - 1.0) < 0.5
    assert 0.3 < skin.mean() < 0.9, "the camera frames the face"
    assert np.all(np.isfinite(result.linear))
    assert result.linear[skin].mean() > 0.05
