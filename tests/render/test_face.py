"""The shipped face: MediaPipe's canonical model subdivided, smoothed and in mm; its licence; the
built-in ``face`` scene."""

from __future__ import annotations

import numpy as np
import pytest

from dermis.render.face import FACE_LICENSE, FACE_NOTICE, _read_obj, face_data_file, face_mesh, loop_subdivide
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


def test_loop_subdivision_matches_trimesh():
    from trimesh.remesh import subdivide_loop

    positions, _, triangles = _read_obj(face_data_file().read_text(encoding="utf-8"))
    ours, ours_triangles = loop_subdivide(positions, triangles)
    theirs, theirs_triangles = subdivide_loop(positions, triangles, iterations=1)
    assert ours.shape == theirs.shape and ours_triangles.shape == theirs_triangles.shape
    # The same vertices, possibly in another order: a one-to-one nearest-neighbour match.
    from scipy.spatial import cKDTree

    distance, match = cKDTree(np.asarray(theirs)).query(ours)
    assert distance.max() < 1e-12
    assert np.unique(match).size == len(ours)
    # The original vertices come first, moved by the even stencil.
    assert np.abs(ours[: len(positions)] - positions).max() > 1e-3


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
