"""The face dermis ships: MediaPipe's canonical face model, subdivided and smoothed, in mm.

The package holds the original file (``dermis/data/meshes/canonical_face_model.obj``, 468
vertices, centimetres, Apache-2.0, with its licence and notice beside it); :func:`face_mesh`
prepares it with trimesh on first use and keeps the result for the process:

1. read the OBJ in file order (positions, UVs and triangles; every vertex has one UV);
2. two steps of Loop (1987) subdivision (``trimesh.remesh.subdivide_loop``), 468 -> 7,257
   vertices; the UVs go through the same stencils (they are affine, so UVs stay a smooth
   parameterisation);
3. Taubin (1995) lambda|mu smoothing (``trimesh.smoothing.filter_taubin``) with the uniform
   umbrella Laplacian over each vertex's edge neighbours, which removes the base mesh's facets
   without shrinking it;
4. centimetres -> millimetres; area-weighted vertex normals; per-vertex curvature
   (:func:`dermis.render.curvature.vertex_curvature`, as for every mesh).

Axes: +Y up, the face looks along +Z, the midline is x = 0; about 154 mm wide (ear to ear) and
175 mm tall (forehead to chin). The surface is open behind the face (one boundary loop).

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
from dermis.render.meshes import Mesh

#: Package folder and file of the face, its licence and its notice.
FACE_FILE = "canonical_face_model.obj"
FACE_LICENSE = "LICENSE-Apache-2.0.txt"
FACE_NOTICE = "NOTICE.md"
#: The OBJ's unit, in mm (MediaPipe's canonical model is in centimetres).
CONSTANT_FACE_UNIT_MM = 10.0
#: Loop subdivision steps (two give about 7,300 vertices, 14,400 triangles).
CONSTANT_FACE_SUBDIVISIONS = 2
#: Taubin smoothing: lambda|mu rounds and the lambda, mu pair (mu < -lambda < 0 keeps the volume;
#: Taubin 1995 uses a pass-band k_PB = 1/lambda + 1/mu of about 0.1).
CONSTANT_FACE_SMOOTHING = (10, 0.5, -0.53)


def face_data_file(name: str = FACE_FILE):
    """A :class:`importlib.resources` path of a file in ``dermis/data/meshes``."""
    return resources.files("dermis").joinpath("data", "meshes", name)


def _umbrella_operator(mesh):
    """The uniform ("umbrella") neighbour-averaging operator of a mesh, for Taubin smoothing.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        n vertices.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n, n)
        Row i holds 1/k_i at each of vertex i's k_i edge neighbours.

    Notes
    -----
    trimesh's default operator for :func:`trimesh.smoothing.filter_taubin` is built from the
    directed face edges, so a boundary vertex sees only one of its two boundary neighbours and
    the open rim drifts along itself (2 mm here, and the face is no longer mirror-symmetric);
    built from the undirected edges, every vertex sees all its neighbours.
    """
    from trimesh.graph import edges_to_coo

    edges = mesh.edges_unique
    adjacency = edges_to_coo(np.vstack([edges, edges[:, ::-1]]), count=len(mesh.vertices)).astype(np.float64)
    adjacency = adjacency.tocsr()
    return adjacency.multiply(1.0 / adjacency.sum(axis=1)).tocsr()


@lru_cache(maxsize=1)
def _face_arrays() -> tuple[np.ndarray, ...]:
    import trimesh
    from trimesh.geometry import mean_vertex_normals
    from trimesh.remesh import subdivide_loop
    from trimesh.smoothing import filter_taubin

    try:
        with face_data_file().open("rb") as file:
            # maintain_order: vertices in the file's order, one per "v" line (each has one UV).
            base = trimesh.load(file, file_type="obj", process=False, maintain_order=True)
    except OSError as error:
        raise DermisError(f"the packaged face mesh cannot be read ({error}); reinstall dermis") from None
    if not isinstance(base, trimesh.Trimesh):
        raise DermisError("the packaged face mesh is not a triangle mesh; reinstall dermis")
    uv = getattr(base.visual, "uv", None)
    if uv is None or len(uv) != len(base.vertices):
        raise DermisError("the packaged face mesh has no UV per vertex; reinstall dermis")
    # subdivide_loop takes (n, 3) points: UVs ride along as (u, v, 0); the triangles depend only
    # on the input triangles, so both calls return the same ones.
    positions, triangles = subdivide_loop(base.vertices, base.faces, iterations=CONSTANT_FACE_SUBDIVISIONS)
    uvs, _ = subdivide_loop(np.column_stack([uv, np.zeros(len(uv))]), base.faces, CONSTANT_FACE_SUBDIVISIONS)
    fine = trimesh.Trimesh(positions, triangles, process=False)
    rounds, lam, mu = CONSTANT_FACE_SMOOTHING
    # trimesh counts half-steps and takes mu's magnitude as nu.
    filter_taubin(fine, lamb=lam, nu=-mu, iterations=2 * rounds, laplacian_operator=_umbrella_operator(fine))
    smoothed = np.asarray(fine.vertices, dtype=np.float64) * CONSTANT_FACE_UNIT_MM
    triangles = np.asarray(triangles, dtype=np.int64)
    # Unnormalised cross products (twice the triangle areas) summed per vertex: area weighting.
    p = smoothed[triangles]
    normals = mean_vertex_normals(len(smoothed), triangles, np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]))
    curvature = vertex_curvature(smoothed, normals, triangles)
    return smoothed, normals, uvs[:, :2], triangles, curvature


def face_mesh() -> Mesh:
    """MediaPipe's canonical face, subdivided, smoothed and in mm (see the module notes).

    Returns
    -------
    Mesh
        7,257 vertices and 14,368 counter-clockwise triangles (outward normals), positions in
        mm, UVs from the original file, per-vertex curvature in 1/mm. Prepared once per process
        (about 0.1 s, plus trimesh's import); each call returns new arrays.

    Raises
    ------
    DermisError
        If the packaged file is missing or unreadable.
    """
    positions, normals, uvs, triangles, curvature = _face_arrays()
    return Mesh(positions.copy(), normals.copy(), uvs.copy(), triangles.copy(), curvature.copy())
