"""The scanned head dermis ships: Lee Perry-Smith's "Infinite" scan with its maps, in mm.

The package holds the files as published with three.js (``dermis/data/meshes/lee-perry-smith``:
the mesh, 1024 x 1024 albedo, tangent-space normal and specular maps, the original licence and a
notice with the attribution CC BY 3.0 asks for). :func:`head_mesh` reads them once per process:

- **Scale.** The file has no unit (about +-4.3 wide with the shoulders). Its cranium is 3.13 units
  wide above the ears and 4.08 long (glabella to the back of the head); at
  :data:`CONSTANT_HEAD_UNIT_MM` = 48 mm per unit those are 150 mm and 196 mm, an adult's head
  breadth and length (Farkas 1994 gives about 150 and 195 mm for adult men). The top of the head
  is at y = 191 mm, the nose tip at (-4, 53, 124) mm.
- **Axes.** +Y up, the face looks along +Z, the midline is near x = 0 (the mesh's own origin).
- **UVs.** Stored with v up (OBJ's convention, as three.js reads them with ``flipY`` textures);
  trimesh turns glTF's v over on load, so it is turned back here, and the images are stored with
  row 0 at v = 0 like every texture of the renderer.
- **Albedo** is sRGB-encoded in the file and decoded to linear Rec. 709 here.
- **Normals.** The tangent-space map is in OpenGL's convention (green = +v), checked in the tests
  against the scan's displacement map; the renderer applies it with a per-pixel cotangent frame
  from the UV derivatives (``shaders/gbuffer.frag``, as three.js does for meshes without a tangent
  attribute), so no tangent is stored.
- **Specular**: the grey map multiplies the material's Kelemen intensity ``specular`` per texel
  (0 under the hair and in the eyes, about 0.24 on the cheeks, 0.45 on the nose and forehead).
- **Curvature**: per vertex on the real mesh (:func:`dermis.render.curvature.vertex_curvature`).

The mesh is open at the neck and shoulders; the ears are real, thin ears.

References
----------
.. [1] Lee Perry-Smith, "Infinite, 3D Head Scan" (Infinite-Realities, www.ir-ltd.net), based on a
   work at www.triplegangers.com, CC BY 3.0.
.. [2] Farkas, L. G. (1994). Anthropometry of the Head and Face, 2nd ed. Raven Press.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from typing import cast

import numpy as np

from dermis.errors import DermisError
from dermis.render.meshes import Mesh

#: Package folder of the scan, and its files.
HEAD_FOLDER = "lee-perry-smith"
HEAD_MESH = "LeePerrySmith.glb"
HEAD_ALBEDO = "Map-COL.jpg"
HEAD_NORMAL = "Infinite-Level_02_Tangent_SmoothUV.jpg"
HEAD_SPECULAR = "Map-SPEC.jpg"
HEAD_LICENSE = "LeePerrySmith_License.txt"
HEAD_NOTICE = "NOTICE.md"
#: Millimetres per unit of the file (module notes: head breadth 150 mm).
CONSTANT_HEAD_UNIT_MM = 48.0

#: The attribution CC BY 3.0 asks for, with what dermis changed (README, report, viewer footer).
HEAD_ATTRIBUTION = (
    '"Infinite, 3D Head Scan" by Lee Perry-Smith (Infinite-Realities, www.ir-ltd.net), based on a work at '
    "www.triplegangers.com, licensed under CC BY 3.0 (https://creativecommons.org/licenses/by/3.0/). "
    "Changes: rescaled to millimetres (48 mm per unit)."
)


def head_data_file(name: str):
    """A :class:`importlib.resources` path of a file of the scan."""
    return resources.files("dermis").joinpath("data", "meshes", HEAD_FOLDER, name)


def _image(name: str) -> np.ndarray:
    """A packaged map as float32 in [0, 1], (1024, 1024, 3), row 0 at v = 0 (the image's bottom)."""
    from PIL import Image

    try:
        with head_data_file(name).open("rb") as file, Image.open(file) as image:
            array = np.asarray(image.convert("RGB"), dtype=np.float32) / 255.0
    except OSError as error:
        raise DermisError(f"the packaged head's {name} cannot be read ({error}); reinstall dermis") from None
    return np.ascontiguousarray(array[::-1])


@lru_cache(maxsize=1)
def _head_arrays() -> tuple[np.ndarray, ...]:
    import trimesh

    from dermis.io import srgb_decode
    from dermis.render.curvature import vertex_curvature

    try:
        with head_data_file(HEAD_MESH).open("rb") as file:
            scene = cast(trimesh.Scene, trimesh.load(file, file_type="glb", force="scene", process=False))
    except (OSError, ValueError) as error:
        raise DermisError(f"the packaged head mesh cannot be read ({error}); reinstall dermis") from None
    (geometry,) = scene.dump()
    geometry = cast(trimesh.Trimesh, geometry)
    positions = np.asarray(geometry.vertices, dtype=np.float64) * CONSTANT_HEAD_UNIT_MM
    triangles = np.asarray(geometry.faces, dtype=np.int64)
    normals = np.asarray(geometry.vertex_normals, dtype=np.float64)
    uvs = np.asarray(getattr(geometry.visual, "uv", None), dtype=np.float64).copy()
    if uvs.shape != (len(positions), 2):
        raise DermisError("the packaged head mesh has no UV per vertex; reinstall dermis")
    uvs[:, 1] = 1.0 - uvs[:, 1]  # back to the file's v-up UVs (module notes)
    curvature = vertex_curvature(positions, normals, triangles)
    albedo = srgb_decode(_image(HEAD_ALBEDO)).astype(np.float32)
    normal_map = _image(HEAD_NORMAL)
    specular = np.ascontiguousarray(_image(HEAD_SPECULAR)[..., 0])
    return positions, normals, uvs, triangles, curvature, albedo, normal_map, specular


def head_mesh() -> Mesh:
    """Lee Perry-Smith's scanned head in mm, with its albedo, normal and specular maps.

    Returns
    -------
    Mesh
        9,279 vertices and 17,684 triangles (see the module notes for units, axes and maps).
        Read once per process (about 0.3 s); each call returns new vertex arrays and shares the
        read-only maps.

    Raises
    ------
    DermisError
        If a packaged file is missing or unreadable.
    """
    positions, normals, uvs, triangles, curvature, albedo, normal_map, specular = _head_arrays()
    return Mesh(
        positions.copy(),
        normals.copy(),
        uvs.copy(),
        triangles.copy(),
        curvature.copy(),
        albedo_map=albedo,
        normal_map=normal_map,
        specular_map=specular,
    )
