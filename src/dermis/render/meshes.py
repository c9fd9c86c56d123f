"""Triangle meshes the renderer draws: built-in shapes and glTF/GLB/OBJ files (via trimesh).

All positions are in millimetres. Built-in shapes:

- :func:`sphere_mesh`: a UV sphere (analytic normals, curvature exactly 1/r);
- :func:`slab_mesh`: a closed box of a given thickness, optionally bent around a vertical axis
  (the ``ear`` scene's thin curved slab) and tapered, for translucency;
- :func:`plane_mesh`: a flat rectangle facing +z.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import cast

import numpy as np

from dermis.errors import DermisError
from dermis.io.reading import MAX_IMAGE_TEXELS
from dermis.render.curvature import vertex_curvature


@dataclass
class Mesh:
    """Vertex arrays of one drawable mesh.

    Attributes
    ----------
    positions : ndarray, shape (n, 3), float32, mm
    normals : ndarray, shape (n, 3), float32, unit
    uvs : ndarray, shape (n, 2), float32
    curvature : ndarray, shape (n,), float32, 1/mm
    indices : ndarray, shape (m, 3), uint32
    albedo_map : ndarray, shape (h, w, 3), float32 linear, or None
    normal_map : ndarray, shape (h, w, 3), float32 in [0, 1] (tangent space), or None
    specular_map : ndarray, shape (h, w), float32 in [0, 1], or None
        Multiplies the material's specular intensity per texel.

    Every map has row 0 at v = 0.
    """

    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    indices: np.ndarray
    curvature: np.ndarray | None = None
    albedo_map: np.ndarray | None = None
    normal_map: np.ndarray | None = None
    specular_map: np.ndarray | None = None

    def __post_init__(self):
        self.positions = np.ascontiguousarray(self.positions, dtype=np.float32)
        self.normals = np.ascontiguousarray(self.normals, dtype=np.float32)
        self.uvs = np.ascontiguousarray(self.uvs, dtype=np.float32)
        self.indices = np.ascontiguousarray(self.indices, dtype=np.uint32).reshape(-1, 3)
        if self.curvature is None:
            self.curvature = vertex_curvature(self.positions, self.normals, self.indices)

    def interleaved(self) -> np.ndarray:
        """Vertex buffer rows (position 3, normal 3, uv 2, curvature 1), float32, shape (n, 9)."""
        assert self.curvature is not None  # filled in by __post_init__
        return np.hstack([self.positions, self.normals, self.uvs, self.curvature[:, None]]).astype(np.float32)

    @cached_property
    def surface_map(self) -> np.ndarray | None:
        """The albedo (rgb) and specular (a) maps as one RGBA image for the G-buffer pass, or None
        without either (a missing one is 1: the object's albedo or the material's intensity)."""
        if self.albedo_map is None and self.specular_map is None:
            return None
        first = self.albedo_map if self.albedo_map is not None else self.specular_map
        assert first is not None  # one of the two, checked above
        shape = first.shape[:2]
        if self.albedo_map is not None and self.specular_map is not None and self.specular_map.shape != shape:
            raise DermisError(
                f"the albedo map ({shape[1]} x {shape[0]}) and the specular map "
                f"({self.specular_map.shape[1]} x {self.specular_map.shape[0]}) must have the same size"
            )
        rgba = np.ones((*shape, 4), np.float32)
        if self.albedo_map is not None:
            rgba[..., :3] = self.albedo_map
        if self.specular_map is not None:
            rgba[..., 3] = self.specular_map
        return rgba

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(minimum corner, maximum corner), mm."""
        return self.positions.min(axis=0), self.positions.max(axis=0)


def _grid_indices(rows: int, columns: int, offset: int = 0, flip: bool = False) -> np.ndarray:
    """Two triangles per cell of a (rows + 1) x (columns + 1) vertex grid, counter-clockwise."""
    r, c = np.meshgrid(np.arange(rows), np.arange(columns), indexing="ij")
    a = (r * (columns + 1) + c).ravel() + offset
    b, d = a + 1, a + columns + 1
    e = d + 1
    triangles = np.concatenate([np.stack([a, b, e], 1), np.stack([a, e, d], 1)])
    return triangles[:, ::-1] if flip else triangles


def sphere_mesh(radius: float = 5.0, segments: int = 128, rings: int = 64) -> Mesh:
    """UV sphere centred at the origin.

    Parameters
    ----------
    radius : float
        Radius in mm, > 0.
    segments, rings : int
        Subdivisions in longitude and latitude.
    """
    if not radius > 0:
        raise DermisError(f"sphere radius must be > 0 mm, got {radius}")
    v, u = np.meshgrid(np.linspace(0.0, 1.0, rings + 1), np.linspace(0.0, 1.0, segments + 1), indexing="ij")
    theta, phi = np.pi * v, 2.0 * np.pi * u
    normals = np.stack([np.sin(theta) * np.sin(phi), np.cos(theta), np.sin(theta) * np.cos(phi)], -1).reshape(-1, 3)
    uvs = np.stack([u, 1.0 - v], -1).reshape(-1, 2)
    indices = _grid_indices(rings, segments, flip=True)
    curvature = np.full(normals.shape[0], 1.0 / radius, dtype=np.float32)
    return Mesh(normals * radius, normals, uvs, indices, curvature)


def plane_mesh(width: float, height: float, divisions: int = 1) -> Mesh:
    """Rectangle in the z = 0 plane facing +z, centred at the origin (mm)."""
    if not (width > 0 and height > 0):
        raise DermisError(f"plane size must be > 0 mm, got {width} x {height}")
    y, x = np.meshgrid(np.linspace(-0.5, 0.5, divisions + 1), np.linspace(-0.5, 0.5, divisions + 1), indexing="ij")
    positions = np.stack([x * width, y * height, np.zeros_like(x)], -1).reshape(-1, 3)
    normals = np.tile([0.0, 0.0, 1.0], (positions.shape[0], 1))
    uvs = np.stack([x + 0.5, y + 0.5], -1).reshape(-1, 2)
    return Mesh(positions, normals, uvs, _grid_indices(divisions, divisions), np.zeros(positions.shape[0]))


def _bend(points: np.ndarray, bend_radius: float | None) -> np.ndarray:
    """Wrap x around a vertical cylinder of radius ``bend_radius`` (z towards the axis' outside)."""
    if not bend_radius:
        return points
    x, y, z = points[..., 0], points[..., 1], points[..., 2]
    angle = x / bend_radius
    rho = bend_radius + z
    return np.stack([rho * np.sin(angle), y, rho * np.cos(angle) - bend_radius], -1)


def _vertex_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals of a triangle list."""
    p = positions[indices]
    face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    normals = np.zeros_like(positions)
    for k in range(3):
        np.add.at(normals, indices[:, k], face)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-30)


def slab_mesh(
    width: float,
    height: float,
    thickness: float | tuple[float, float],
    bend_radius: float | None = None,
    divisions: int = 48,
) -> Mesh:
    """Closed slab centred at the origin, front face towards +z.

    Parameters
    ----------
    width, height : float
        Extent along x and y, mm.
    thickness : float or (float, float)
        Thickness in mm; a pair tapers linearly from the first value at x = -width/2 to the second
        at x = +width/2.
    bend_radius : float, optional
        Bend the slab around a vertical axis behind it (mm); None keeps it flat.
    divisions : int
        Grid subdivisions of the front and back faces.

    Notes
    -----
    The faces are separate vertex sets (sharp edges); the front and back sit at z = +t/2 and -t/2
    before bending, so a ray along z through the flat slab crosses exactly the thickness t.
    """
    t0, t1 = (float(t) for t in np.broadcast_to(np.asarray(thickness, dtype=np.float64), (2,)))
    if not (width > 0 and height > 0 and t0 > 0 and t1 > 0):
        raise DermisError(f"slab sizes must be > 0 mm, got {width} x {height} x ({t0}, {t1})")
    n = divisions
    y, x = np.meshgrid(np.linspace(-0.5, 0.5, n + 1) * height, np.linspace(-0.5, 0.5, n + 1) * width, indexing="ij")
    half = 0.5 * (t0 + (t1 - t0) * (x / width + 0.5))
    front = np.stack([x, y, half], -1)
    back = np.stack([x, y, -half], -1)
    uv = np.stack([x / width + 0.5, y / height + 0.5], -1).reshape(-1, 2)
    parts = [(front.reshape(-1, 3), uv, _grid_indices(n, n)), (back.reshape(-1, 3), uv, _grid_indices(n, n, flip=True))]
    # The four sides: strips between the front and back boundaries.
    for edge, flip in ((front[0], False), (front[-1], True), (front[:, 0], True), (front[:, -1], False)):
        strip_back = edge * np.array([1.0, 1.0, -1.0])
        points = np.stack([strip_back, edge], 0).reshape(-1, 3)
        strip_uv = np.zeros((points.shape[0], 2))
        parts.append((points, strip_uv, _grid_indices(1, n, flip=flip)))
    positions, uvs, indices, normals = [], [], [], []
    offset = 0
    for points, part_uv, part_indices in parts:
        bent = _bend(points, bend_radius)
        positions.append(bent)
        uvs.append(part_uv)
        indices.append(part_indices + offset)
        normals.append(_vertex_normals(bent, part_indices))
        offset += points.shape[0]
    return Mesh(np.concatenate(positions), np.concatenate(normals), np.concatenate(uvs), np.concatenate(indices))


def _texture_image(image, source: str, max_texels: int) -> np.ndarray | None:
    """A PIL image as float32 RGB in [0, 1] (still encoded), flipped so row 0 is v = 0."""
    if image is None:
        return None
    width, height = image.size
    if width * height > max_texels:
        raise DermisError(
            f"mesh file {source}: a {width} x {height} texture, more than {max_texels} texels; downsample it"
        )
    array = np.asarray(image.convert("RGB"), dtype=np.float32) / 255.0
    return np.ascontiguousarray(array[::-1])


def load_mesh_file(path, scale: float | None = None) -> list[Mesh]:
    """Meshes of a glTF/GLB or OBJ file, in mm, with albedo and normal maps when present.

    Parameters
    ----------
    path : str or Path
        ``.gltf``, ``.glb`` or ``.obj`` file.
    scale : float, optional
        Multiplier from the file's unit to mm. Default: 1000 for glTF (metres by the glTF 2.0
        specification), 1 for OBJ (no unit; assumed mm).

    Returns
    -------
    list of Mesh
        One per primitive, with the scene graph's transforms applied.

    Raises
    ------
    DermisError
        If the file is missing, of another type, unreadable or holds no triangles.
    """
    import trimesh

    from dermis.io.reading import MAX_BINARY_FILE_BYTES

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gltf", ".glb", ".obj"):
        raise DermisError(f"mesh files must be .gltf, .glb or .obj, got {path.name}")
    if not path.is_file():
        raise DermisError(f"mesh file not found: {path}")
    if path.stat().st_size > MAX_BINARY_FILE_BYTES:
        raise DermisError(f"mesh file {path} is larger than dermis reads ({MAX_BINARY_FILE_BYTES >> 20} MiB)")
    if scale is None:
        scale = 1000.0 if suffix in (".gltf", ".glb") else 1.0
    try:
        loaded = cast(trimesh.Scene, trimesh.load(str(path), force="scene", process=False))
        geometries = loaded.dump()
    except Exception as error:  # trimesh raises many exception types for malformed files
        raise DermisError(f"cannot read mesh file {path}: {error}") from None
    return _meshes(geometries, str(path), scale)


def load_mesh_bytes(
    data: bytes,
    file_name: str,
    scale: float | None = None,
    max_vertices: int = 2**31,
    max_texels: int = MAX_IMAGE_TEXELS,
) -> list[Mesh]:
    """Meshes of a glTF/GLB or OBJ file's bytes, as :func:`load_mesh_file` reads the file: for a
    mesh that arrives over the network (``dermis view``'s upload) and is never written.

    Nothing is read besides ``data``: a ``.gltf`` must embed its buffers and images as ``data:``
    URIs (or be a ``.glb``), and an ``.obj``'s ``.mtl`` is not looked for.

    Parameters
    ----------
    data : bytes
    file_name : str
        The file's name; only its suffix is used (which parser, and the unit as for
        :func:`load_mesh_file`), never as a path.
    scale : float, optional
        As for :func:`load_mesh_file`.
    max_vertices : int
        Most vertices accepted over every primitive.
    max_texels : int
        Most texels accepted in one texture (width x height).

    Raises
    ------
    DermisError
        For another suffix, malformed data, a reference to another file, no triangles, or more
        than the limits allow.
    """
    import io

    import trimesh

    suffix = Path(str(file_name).replace("\\", "/")).suffix.lower()
    if suffix not in (".gltf", ".glb", ".obj"):
        raise DermisError(f"mesh files must be .gltf, .glb or .obj, got {file_name!r}")
    if suffix == ".gltf":
        _check_embedded(data, file_name)
    if scale is None:
        scale = 1000.0 if suffix in (".gltf", ".glb") else 1.0
    try:
        # No resolver: a reference to another file fails instead of being looked up on this machine.
        loaded = trimesh.load(io.BytesIO(data), file_type=suffix[1:], force="scene", process=False, resolver=None)
        geometries = cast(trimesh.Scene, loaded).dump()
    except Exception as error:  # trimesh raises many exception types for malformed files
        raise DermisError(f"cannot read mesh file {file_name}: {error}") from None
    return _meshes(geometries, file_name, scale, max_vertices, max_texels)


def _check_embedded(data: bytes, file_name: str) -> None:
    """Refuse a glTF document whose buffers or images are other files (only ``data:`` URIs)."""
    import json

    try:
        document = json.loads(data)
    except (ValueError, RecursionError):
        raise DermisError(f"cannot read mesh file {file_name}: it is not glTF JSON") from None
    for key in ("buffers", "images"):
        items = document.get(key, []) if isinstance(document, dict) else []
        for item in items if isinstance(items, list) else []:
            uri = item.get("uri") if isinstance(item, dict) else None
            if isinstance(uri, str) and not uri.startswith("data:"):
                raise DermisError(
                    f"mesh file {file_name} refers to another file ({uri[:60]!r}); embed it as a data: URI or use .glb"
                )


def _meshes(
    geometries, source: str, scale: float, max_vertices: int = 2**31, max_texels: int = MAX_IMAGE_TEXELS
) -> list[Mesh]:
    """The triangle meshes among trimesh's ``geometries``, checked, in mm (see :func:`load_mesh_file`)."""
    import trimesh

    from dermis.io import srgb_decode

    vertices = sum(len(g.vertices) for g in geometries if isinstance(g, trimesh.Trimesh) and len(g.faces))
    if vertices > max_vertices:
        raise DermisError(f"mesh file {source} has {vertices} vertices, more than {max_vertices}; decimate it")
    meshes = []
    for geometry in geometries:
        if not isinstance(geometry, trimesh.Trimesh) or len(geometry.faces) == 0:
            continue
        positions = np.asarray(geometry.vertices, dtype=np.float64) * scale
        faces = np.asarray(geometry.faces, dtype=np.int64)
        # trimesh (process=False) passes a file's indices through unchecked; refuse them here.
        outside = faces[(faces < 0) | (faces >= len(positions))]
        if outside.size:
            raise DermisError(
                f"mesh file {source}: a triangle uses vertex {int(outside[0])} but the mesh has "
                f"{len(positions)} vertices (0..{len(positions) - 1}); the file is malformed"
            )
        if not np.isfinite(positions).all():
            raise DermisError(f"mesh file {source}: vertex positions include NaN or infinity; the file is malformed")
        normals = np.asarray(geometry.vertex_normals, dtype=np.float64)
        visual = geometry.visual
        uvs = getattr(visual, "uv", None)
        uvs = np.zeros((positions.shape[0], 2)) if uvs is None or len(uvs) != len(positions) else np.asarray(uvs)
        material = getattr(visual, "material", None)
        albedo = getattr(material, "baseColorTexture", None) or getattr(material, "image", None)
        albedo_map = _texture_image(albedo, source, max_texels)
        if albedo_map is not None:
            albedo_map = srgb_decode(albedo_map).astype(np.float32)
        normal_map = _texture_image(getattr(material, "normalTexture", None), source, max_texels)
        meshes.append(Mesh(positions, normals, uvs, faces, albedo_map=albedo_map, normal_map=normal_map))
    if not meshes:
        raise DermisError(f"mesh file {source} holds no triangles")
    return meshes
