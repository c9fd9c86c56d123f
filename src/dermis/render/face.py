"""The face dermis ships: MediaPipe's canonical face model, subdivided and smoothed, in mm.

The package holds the original file (``dermis/data/meshes/canonical_face_model.obj``, 468
vertices, centimetres, Apache-2.0, with its licence and notice beside it); :func:`face_mesh`
prepares it on first use and keeps the result for the process:

1. read the OBJ (positions, UVs and triangles; every vertex has one UV);
2. two steps of Loop (1987) subdivision (:func:`loop_subdivide`), 468 -> 7,257 vertices; UVs go
   through the same stencils (they are affine, so UVs stay a smooth parameterisation);
3. Taubin (1995) lambda|mu smoothing, which removes the base mesh's facets without shrinking it;
4. centimetres -> millimetres; area-weighted vertex normals; per-vertex curvature
   (:func:`dermis.render.curvature.vertex_curvature`, as for every mesh).

Axes: +Y up, the face looks along +Z, the midline is x = 0; about 155 mm wide (ear to ear) and
177 mm tall (forehead to chin). The surface is open behind the face (one boundary loop).

References
----------
.. [1] Loop, C. (1987). Smooth subdivision surfaces based on triangles. Master's thesis,
   University of Utah.
.. [2] Taubin, G. (1995). A signal processing approach to fair surface design. SIGGRAPH 95,
   351-358.
.. [3] Kartynnik, Y., Ablavatski, A., Grishchenko, I., Grundmann, M. (2019). Real-time facial
   surface geometry from monocular video on mobile GPUs. CVPR Workshops (the canonical face model
   of MediaPipe Face Mesh).
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources

import numpy as np

from dermis.errors import DermisError
from dermis.render.curvature import vertex_curvature
from dermis.render.meshes import Mesh, _vertex_normals

#: Package folder and file of the face, its licence and its notice.
FACE_FILE = "canonical_face_model.obj"
FACE_LICENSE = "LICENSE-Apache-2.0.txt"
FACE_NOTICE = "NOTICE.md"
#: The OBJ's unit, in mm (MediaPipe's canonical model is in centimetres).
CONSTANT_FACE_UNIT_MM = 10.0
#: Loop subdivision steps (two give about 7,300 vertices, 14,400 triangles).
CONSTANT_FACE_SUBDIVISIONS = 2
#: Taubin smoothing: iterations and the lambda, mu pair (mu < -lambda < 0 keeps the volume;
#: Taubin 1995 uses a pass-band k_PB = 1/lambda + 1/mu of about 0.1).
CONSTANT_FACE_SMOOTHING = (10, 0.5, -0.53)


def face_data_file(name: str = FACE_FILE):
    """A :class:`importlib.resources` path of a file in ``dermis/data/meshes``."""
    return resources.files("dermis").joinpath("data", "meshes", name)


def _read_obj(text: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions (n, 3), uvs (n, 2), triangles (m, 3)) of an OBJ whose vertices each have one UV."""
    points: list[list[float]] = []
    uvs: list[list[float]] = []
    corners: list[list[list[int]]] = []
    for line in text.splitlines():
        fields = line.split()
        if not fields:
            continue
        if fields[0] == "v":
            points.append([float(value) for value in fields[1:4]])
        elif fields[0] == "vt":
            uvs.append([float(value) for value in fields[1:3]])
        elif fields[0] == "f":
            corners.append([[int(index) for index in corner.split("/")[:2]] for corner in fields[1:]])
    triangles = np.asarray(corners, dtype=np.int64) - 1  # (m, 3, 2): vertex and UV indices
    positions = np.asarray(points, dtype=np.float64)
    uv_table = np.asarray(uvs, dtype=np.float64)
    per_vertex = np.zeros((positions.shape[0], 2))
    per_vertex[triangles[..., 0].ravel()] = uv_table[triangles[..., 1].ravel()]
    return positions, per_vertex, triangles[..., 0]


def loop_subdivide(points: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One step of Loop (1987) subdivision, boundaries included.

    Parameters
    ----------
    points : ndarray, shape (n, d)
        Per-vertex values (positions, UVs, ...); every column goes through the same stencils.
    triangles : ndarray, shape (m, 3)
        Vertex indices, consistently wound.

    Returns
    -------
    points : ndarray, shape (n + e, d)
        The n moved original ("even") vertices first, then one new ("odd") vertex per edge.
    triangles : ndarray, shape (4 m, 3)
        Each triangle split in four with its winding kept.

    Notes
    -----
    Odd vertex on an interior edge (a, b) with opposite vertices c, d: 3/8 (a + b) + 1/8 (c + d);
    on a boundary edge: (a + b) / 2. Even vertex of valence k: (1 - k beta) v + beta sum of its
    neighbours, beta = (5/8 - (3/8 + cos(2 pi / k) / 4)^2) / k; on the boundary:
    3/4 v + 1/8 (b0 + b1), b0 and b1 its two boundary neighbours.
    """
    points = np.asarray(points, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64)
    n = points.shape[0]
    corners = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    opposite = np.concatenate([triangles[:, 2], triangles[:, 0], triangles[:, 1]])
    edges, edge_of_corner, uses = np.unique(np.sort(corners, axis=1), axis=0, return_inverse=True, return_counts=True)
    edge_of_corner = edge_of_corner.reshape(-1)
    boundary = uses == 1
    opposite_sum = np.zeros((edges.shape[0], points.shape[1]))
    np.add.at(opposite_sum, edge_of_corner, points[opposite])
    ends = points[edges[:, 0]] + points[edges[:, 1]]
    odd = np.where(boundary[:, None], 0.5 * ends, 0.375 * ends + 0.125 * opposite_sum)

    valence = np.bincount(edges.ravel(), minlength=n).astype(np.float64)
    neighbour_sum = np.zeros_like(points)
    np.add.at(neighbour_sum, edges[:, 0], points[edges[:, 1]])
    np.add.at(neighbour_sum, edges[:, 1], points[edges[:, 0]])
    k = np.maximum(valence, 1.0)
    beta = (0.625 - (0.375 + 0.25 * np.cos(2.0 * np.pi / k)) ** 2) / k
    even = (1.0 - k * beta)[:, None] * points + beta[:, None] * neighbour_sum
    boundary_edges = edges[boundary]
    on_boundary = np.zeros(n, dtype=bool)
    on_boundary[boundary_edges.ravel()] = True
    boundary_sum = np.zeros_like(points)
    np.add.at(boundary_sum, boundary_edges[:, 0], points[boundary_edges[:, 1]])
    np.add.at(boundary_sum, boundary_edges[:, 1], points[boundary_edges[:, 0]])
    even[on_boundary] = 0.75 * points[on_boundary] + 0.125 * boundary_sum[on_boundary]

    m = triangles.shape[0]
    mid = n + edge_of_corner.reshape(3, m).T  # odd vertices of edges (0, 1), (1, 2), (2, 0)
    a, b, c = triangles.T
    ab, bc, ca = mid.T
    fine = np.concatenate(
        [np.stack([a, ab, ca], 1), np.stack([b, bc, ab], 1), np.stack([c, ca, bc], 1), np.stack([ab, bc, ca], 1)]
    )
    return np.concatenate([even, odd]), fine


def _taubin(positions: np.ndarray, triangles: np.ndarray, iterations: int, lam: float, mu: float) -> np.ndarray:
    """Taubin's lambda|mu smoothing with the umbrella (uniform neighbour) Laplacian."""
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    count = np.bincount(edges.ravel(), minlength=positions.shape[0]).astype(np.float64)[:, None]
    points = positions.copy()
    for _ in range(iterations):
        for factor in (lam, mu):
            total = np.zeros_like(points)
            np.add.at(total, edges[:, 0], points[edges[:, 1]])
            np.add.at(total, edges[:, 1], points[edges[:, 0]])
            points = points + factor * (total / count - points)
    return points


@lru_cache(maxsize=1)
def _face_arrays() -> tuple[np.ndarray, ...]:
    try:
        text = face_data_file().read_text(encoding="utf-8")
    except OSError as error:
        raise DermisError(f"the packaged face mesh cannot be read ({error}); reinstall dermis") from None
    positions, uvs, triangles = _read_obj(text)
    # Positions and UVs through the same stencils, as one (n, 5) array.
    points = np.column_stack([positions, uvs])
    for _ in range(CONSTANT_FACE_SUBDIVISIONS):
        points, triangles = loop_subdivide(points, triangles)
    smoothed = _taubin(points[:, :3], triangles, *CONSTANT_FACE_SMOOTHING) * CONSTANT_FACE_UNIT_MM
    normals = _vertex_normals(smoothed, triangles)
    curvature = vertex_curvature(smoothed, normals, triangles)
    return smoothed, normals, points[:, 3:5], triangles, curvature


def face_mesh() -> Mesh:
    """MediaPipe's canonical face, subdivided, smoothed and in mm (see the module notes).

    Returns
    -------
    Mesh
        About 7,300 vertices and 14,400 counter-clockwise triangles (outward normals), positions
        in mm, UVs from the original file, per-vertex curvature in 1/mm. Prepared once per process
        (about 0.1 s); each call returns new arrays.

    Raises
    ------
    DermisError
        If the packaged file is missing or unreadable.
    """
    positions, normals, uvs, triangles, curvature = _face_arrays()
    return Mesh(positions.copy(), normals.copy(), uvs.copy(), triangles.copy(), curvature.copy())
