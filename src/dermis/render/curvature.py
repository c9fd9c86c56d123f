"""Per-vertex mesh curvature for the pre-integrated LUT lookup, computed once on load.

Screen-space curvature (``length(fwidth(N)) / length(fwidth(P))``, Penner & Borshukov 2011) is
constant per triangle and shows the mesh's edges. The per-vertex alternative used by NVIDIA
FaceWorks and by Ready at Dawn (The Order: 1886): for every edge (i, j) the curvature along it is
|n_i - n_j| / |p_i - p_j|, which is exactly 1/r on a sphere of radius r; a vertex takes the mean
over its edges, then a few rounds of neighbour averaging remove noise. The result is the
magnitude of curvature in 1/mm (mm positions), the quantity the LUT's v axis is indexed by.
"""

from __future__ import annotations

import numpy as np

#: Rounds of neighbour averaging after the edge estimate (FaceWorks smooths the same way).
CONSTANT_CURVATURE_SMOOTHING_ROUNDS = 2


def mesh_edges(indices: np.ndarray) -> np.ndarray:
    """Unique undirected edges of a triangle list, shape (e, 2), each row sorted."""
    triangles = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    return np.unique(np.sort(edges, axis=1), axis=0)


def vertex_curvature(
    positions, normals, indices, smoothing_rounds: int = CONSTANT_CURVATURE_SMOOTHING_ROUNDS
) -> np.ndarray:
    """Smoothed per-vertex curvature magnitude.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
        Vertex positions, mm.
    normals : array_like, shape (n, 3)
        Unit vertex normals.
    indices : array_like, shape (m, 3) or (3m,)
        Triangle vertex indices.
    smoothing_rounds : int
        Rounds of averaging each vertex with its edge neighbours.

    Returns
    -------
    ndarray, shape (n,), float32
        Curvature in 1/mm (0 for vertices on no edge).
    """
    positions = np.asarray(positions, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    edges = mesh_edges(indices)
    n = positions.shape[0]
    length = np.linalg.norm(positions[edges[:, 0]] - positions[edges[:, 1]], axis=1)
    bend = np.linalg.norm(normals[edges[:, 0]] - normals[edges[:, 1]], axis=1)
    valid = length > 0
    edges, per_edge = edges[valid], bend[valid] / length[valid]
    total = np.zeros(n)
    count = np.zeros(n)
    for column in (0, 1):
        np.add.at(total, edges[:, column], per_edge)
        np.add.at(count, edges[:, column], 1.0)
    curvature = np.divide(total, count, out=np.zeros(n), where=count > 0)
    for _ in range(smoothing_rounds):
        neighbours = np.zeros(n)
        np.add.at(neighbours, edges[:, 0], curvature[edges[:, 1]])
        np.add.at(neighbours, edges[:, 1], curvature[edges[:, 0]])
        curvature = np.divide(curvature + neighbours, 1.0 + count, out=curvature.copy(), where=count > 0)
    return curvature.astype(np.float32)
