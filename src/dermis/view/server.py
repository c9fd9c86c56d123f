"""The ``dermis view`` server: the page's own files, the scene's meshes and the baked frame plans.

Routes (everything else is 404; nothing is read from a path the browser gives):

``GET /``
    The page (``assets/index.html``).
``GET /assets/<name>``
    One of the files shipped in ``dermis/view/assets`` (a fixed list read at start-up).
``GET /lib/lil-gui.js``
    lil-gui's ES module from ``dermis/view/js/node_modules`` (installed by ``scripts/setup.sh``).
``GET /api/scene``
    JSON: the scene's name, camera, lights, bounds, the modes, registered profiles, LUT
    geometries, the query parameters :func:`bake_options` accepts with their ranges and defaults.
``GET /api/mesh/<i>/vertices`` and ``/api/mesh/<i>/indices``
    Mesh ``i``'s interleaved float32 rows (position 3, normal 3, uv 2, curvature 1) and its
    uint32 triangle indices, little-endian.
``GET /api/bake?profile=...&lut_geometry=...&translucency=...&probe=...&size=...&sss_width=...``
    (and ``sss_taps``, ``sss_kernel``, ``curvature``; ``variance_scale`` for a Gaussian-sum
    profile, ``burley_d=r,g,b`` for a Burley one: see :func:`bake_options`)
    The frame plan of every mode (:func:`dermis.view.plan.frame_plan`) for these options, as one
    binary bundle: a little-endian uint32 n, n bytes of UTF-8 JSON (the plan; each baked
    texture's ``offset`` and ``bytes`` in the data part), padding to a multiple of 4, then the
    baked textures as little-endian IEEE half floats, rows from v = 0, channels interleaved, in
    the units and layouts :mod:`dermis.render.tables` gives the headless renderer: the
    pre-integrated LUTs (``lut:<geometry>``), the penumbra LUT, the transmittance T(d), the
    screen-space SSS tables and, with a probe, the skin ZH table. The separable kernel's rows
    travel as the plan's ``u_kernel`` uniform, as the renderer sets them.

``GET /api/kit?profile=...`` (and the profile's parameters as for ``/api/bake``)
    The kit ``dermis bake kit`` writes for that profile, as a zip (:func:`kit_zip`).
``POST /api/upload/profile?name=<file name>``
    A profile file (``.json`` or ``.csv``, as every ``--profile`` option reads) as the raw body,
    at most :data:`PROFILE_UPLOAD_MAX_BYTES`; answers ``{"id", "name", "kind", "parameters",
    "profiles"}``, and ``profile=<id>`` then selects it (see :meth:`ViewState.add_profile`).
``POST /api/upload/scene?name=<file name>``
    A scene file (``.toml``, ``.glb``, ``.gltf``, ``.obj``) as the raw body, at most
    :data:`SCENE_UPLOAD_MAX_BYTES`; answers ``{"id", "scene"}``, and ``scene=<id>`` on the
    routes above then shows it (see :meth:`ViewState.add_scene`).

Every route above but the page's own files takes ``scene=<id>`` (an uploaded scene; absent: the
one the server was started with). ``docs/viewer-api.md`` is the page's side of this contract.

A bad parameter or file gets HTTP 400 with ``{"error": "..."}``; request bodies are refused past
:data:`CONSTANT_MAX_BODY_BYTES`, or the upload routes' own limits (413). Uploads are parsed in
memory and never written; the last :data:`UPLOADED_PROFILES_KEPT` profiles and
:data:`UPLOADED_SCENES_KEPT` scenes are kept. Bundles are kept in a small LRU cache
(:data:`CONSTANT_CACHE_ENTRIES`, over every scene), and at most one bake or upload parse runs at a
time, so many concurrent requests queue instead of multiplying the memory and CPU in use.
"""

from __future__ import annotations

import asyncio
import functools
import json
import re
import struct
import threading
from collections import OrderedDict
from importlib import resources
from pathlib import Path

import numpy as np

from dermis.errors import DermisError

#: Largest request body, bytes, but for the upload routes (their own limits below); a client sending more is cut off.
CONSTANT_MAX_BODY_BYTES = 64 * 1024
#: Bundles kept (a bundle at 512 px is about 0.5 MB).
CONSTANT_CACHE_ENTRIES = 16
#: Frame sizes the page may ask for, pixels per side.
SIZE_RANGE = (16, 2048)
#: Scale of the SSS kernel offsets (1 = the profile's own mm).
SSS_WIDTH_RANGE = (0.05, 8.0)
#: Scale of a Gaussian-sum profile's variances (d'Eon & Luebke 2007's widths squared).
VARIANCE_SCALE_RANGE = (0.25, 4.0)
#: Burley's shape distance d per channel, mm (Christensen & Burley 2015).
BURLEY_D_RANGE = (0.01, 20.0)
#: Longest query string accepted, characters.
CONSTANT_MAX_QUERY = 2048
#: Largest uploaded profile file, bytes (a 10 000-row CSV table is about 0.5 MB).
PROFILE_UPLOAD_MAX_BYTES = 2**20
#: Largest uploaded scene or mesh file, bytes.
SCENE_UPLOAD_MAX_BYTES = 32 * 2**20
#: Uploaded profiles kept (least recently uploaded or used dropped first).
UPLOADED_PROFILES_KEPT = 16
#: Uploaded scenes kept, with their meshes (least recently uploaded or used dropped first).
UPLOADED_SCENES_KEPT = 4
#: Most objects, lights, vertices (over every mesh) and texels (per texture) of an uploaded scene.
UPLOAD_MAX_OBJECTS = 16
UPLOAD_MAX_LIGHTS = 8
UPLOAD_MAX_VERTICES = 2_000_000
UPLOAD_MAX_TEXELS = 2048 * 2048
#: Uploads whose bodies are read at once (each is held in memory until it is parsed).
CONSTANT_UPLOADS_AT_ONCE = 2
#: Prefix of an uploaded profile's or scene's id; the rest is a digest of the file.
UPLOAD_PREFIX = "upload:"
#: Meshes an uploaded TOML scene may name (no file on the server).
UPLOAD_BUILTIN_MESHES = ("sphere", "plane", "slab", "face", "head")

_CONTENT_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript", ".css": "text/css"}
#: The page's files: what ``dermis/view/assets`` holds of these types (listed once, at import).
ASSETS = tuple(
    sorted(
        entry.name
        for entry in resources.files("dermis.view").joinpath("assets").iterdir()
        if entry.is_file() and Path(entry.name).suffix in _CONTENT_TYPES
    )
)


def _lil_gui_path() -> Path:
    return Path(str(resources.files("dermis.view"))) / "js" / "node_modules" / "lil-gui" / "dist" / "lil-gui.esm.js"


def _flag(value: str, name: str) -> bool:
    if value in ("1", "true"):
        return True
    if value in ("0", "false"):
        return False
    raise DermisError(f"{name} must be 0/1 or true/false, got {value[:40]!r}")


# ASCII decimal only: int() and float() also take other scripts' digits and "1_0".
_INTEGER = re.compile(r"[+-]?[0-9]+")
_DECIMAL = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?|[+-]?(nan|inf|infinity)", re.IGNORECASE)


def _number(value: str, name: str, low: float, high: float, integer: bool = False):
    try:
        if not (_INTEGER if integer else _DECIMAL).fullmatch(value):
            raise ValueError(value)
        number = int(value) if integer else float(value)
    except ValueError:
        raise DermisError(f"{name} must be a{'n integer' if integer else ' number'}, got {value[:40]!r}") from None
    if not (low <= number <= high):  # also refuses NaN
        raise DermisError(f"{name} must be in [{low}, {high}], got {value[:40]}")
    return number


def defaults(scene) -> dict:
    """The bake parameters of a scene before the page changes any."""
    return {
        "profile": "dEon2007",
        "lut_geometry": "ring",
        "translucency": scene.settings.translucency,
        "probe": scene.settings.probe,
        "size": 512,
        "sss_width": float(scene.settings.sss_width),
        "sss_taps": int(scene.settings.sss_taps),
        "sss_kernel": scene.settings.sss_kernel,
        "curvature": scene.settings.curvature,
        "variance_scale": None,
        "burley_d": None,
        # Whether the key light (the scene's first) casts a shadow; None for a scene without lights.
        "shadows": bool(scene.lights[0].shadows) if scene.lights else None,
    }


@functools.cache
def _registered(name: str):
    """The registered profile ``name``, built once per process: some are tables computed from a
    model (a second or so each), and every bake and scene answer names profiles. The server never
    changes a profile it holds."""
    from dermis.profiles import profile

    return profile(name)


def _lookup(name: str, uploads=None):
    """The registered profile ``name``, or the uploaded one with that id."""
    if uploads is not None and name in uploads:
        return uploads[name]
    return _registered(name)


def profile_parameters(name: str, uploads=None) -> dict:
    """The adjustable parameters of a registered (or, with ``uploads``, an uploaded) profile and
    their values (empty if none).

    Listing the registered names builds no spectral skin preset: each is a table
    (:func:`dermis.profiles.skin.preset_profile` returns a ``Tabulated``), so it has nothing to
    adjust, and building one takes a second or more. It is built when it is selected or baked.
    """
    from dermis.profiles.skin import PRESETS as SKIN_PRESETS

    if (uploads is None or name not in uploads) and name in SKIN_PRESETS:
        return {}
    data = _lookup(name, uploads).to_dict()
    if data["kind"] == "gaussian_sum":
        return {"variance_scale": 1.0}
    if data["kind"] == "burley":
        return {"burley_d": [float(d) for d in data["shape_distance_mm"]]}
    return {}


def sss_width_range(scene) -> tuple[float, float]:
    """:data:`SSS_WIDTH_RANGE` widened to hold the scene's own ``sss_width`` (a scene file may set
    any value ``dermis render`` accepts, and the page's first bake sends it)."""
    width = float(scene.settings.sss_width)
    return min(SSS_WIDTH_RANGE[0], width), max(SSS_WIDTH_RANGE[1], width)


def build_profile(options: dict, uploads=None):
    """The profile of ``options`` (registered, or an id of ``uploads``) with its adjusted
    parameters applied."""
    from dermis.profiles import from_dict

    base = _lookup(options["profile"], uploads)
    if options["variance_scale"] is None and options["burley_d"] is None:
        return base
    data = base.to_dict()
    if options["variance_scale"] is not None:
        data["variances_mm2"] = [v * options["variance_scale"] for v in data["variances_mm2"]]
    if options["burley_d"] is not None:
        data["shape_distance_mm"] = list(options["burley_d"])
    data["name"] = f"{data['name']} (adjusted)"
    return from_dict(data)


def bake_options(query, scene, uploads=None) -> dict:
    """Checked bake parameters from a query mapping (strings); unknown or repeated keys refused.

    ``uploads`` maps the ids of uploaded profiles to them; ``profile`` may name those too.

    Raises
    ------
    DermisError
        With a message naming the parameter and its allowed values.
    """
    from dermis.profiles import REGISTRY
    from dermis.render.pipeline import LUT_GEOMETRIES
    from dermis.render.scene import CURVATURE_SOURCES, SSS_KERNELS, SSS_TAPS
    from dermis.shaders.codes import PROBE_MODES

    options = defaults(scene)
    if hasattr(query, "multi_items"):
        items = list(query.multi_items())
    else:
        items = list(query.items()) if hasattr(query, "items") else list(query)
    seen = set()
    for key, value in items:
        if key in seen:
            raise DermisError(f"parameter {key[:40]!r} given twice")
        seen.add(key)
        if key == "profile":
            if value not in REGISTRY and (uploads is None or value not in uploads):
                if value.startswith(UPLOAD_PREFIX):
                    raise DermisError(
                        f"uploaded profile {value[:40]!r} is no longer held (the server keeps the last "
                        f"{UPLOADED_PROFILES_KEPT}); upload it again"
                    )
                raise DermisError(f"unknown profile {value[:40]!r}; use one of {', '.join(REGISTRY)} or upload one")
            options[key] = value
        elif key == "lut_geometry":
            if value not in LUT_GEOMETRIES:
                raise DermisError(f"unknown LUT geometry {value[:40]!r}; use one of {', '.join(LUT_GEOMETRIES)}")
            options[key] = value
        elif key == "probe":
            if value not in PROBE_MODES:
                raise DermisError(f"unknown probe {value[:40]!r}; use one of {', '.join(PROBE_MODES)}")
            if value != "none" and scene.probe is None:
                raise DermisError(f"scene {scene.name} has no [probe]; use probe=none")
            options[key] = value
        elif key == "translucency":
            options[key] = _flag(value, key)
        elif key == "shadows":
            if not scene.lights:
                raise DermisError(f"scene {scene.name} has no light to cast a shadow")
            options[key] = _flag(value, key)
        elif key == "size":
            options[key] = _number(value, key, *SIZE_RANGE, integer=True)
        elif key == "sss_width":
            options[key] = _number(value, key, *sss_width_range(scene))
        elif key in ("sss_kernel", "curvature"):
            allowed = SSS_KERNELS if key == "sss_kernel" else CURVATURE_SOURCES
            if value not in allowed:
                raise DermisError(f"unknown {key} {value[:40]!r}; use one of {', '.join(allowed)}")
            options[key] = value
        elif key == "variance_scale":
            options[key] = _number(value, key, *VARIANCE_SCALE_RANGE)
        elif key == "burley_d":
            parts = value.split(",")
            if len(parts) != 3:
                raise DermisError(f"burley_d is three numbers r,g,b in mm, got {value[:40]!r}")
            options[key] = [_number(part, "burley_d", *BURLEY_D_RANGE) for part in parts]
        elif key == "sss_taps":
            taps = _number(value, key, min(SSS_TAPS), max(SSS_TAPS), integer=True)
            if taps not in SSS_TAPS:
                raise DermisError(f"sss_taps must be one of {', '.join(map(str, SSS_TAPS))}, got {taps}")
            options[key] = taps
        else:
            raise DermisError(
                f"unknown parameter {key[:40]!r}; use profile, lut_geometry, translucency, probe, size, sss_width, "
                "sss_taps, sss_kernel, curvature, shadows, variance_scale, burley_d"
            )
    adjustable = profile_parameters(options["profile"], uploads)
    for key in ("variance_scale", "burley_d"):
        if options[key] is not None and key not in adjustable:
            raise DermisError(
                f"{key} does not apply to profile {options['profile']}; it has "
                f"{', '.join(adjustable) if adjustable else 'no adjustable parameters'}"
            )
    return options


def kit_zip(profile_) -> bytes:
    """The kit ``dermis bake kit`` writes for ``profile_``, as the bytes of a zip (folder ``kit/``).

    The kit is baked into a temporary folder that is removed afterwards; entries are sorted and
    dated 1980-01-01, so the same profile gives the same bytes.
    """
    import io
    import tempfile
    import zipfile

    from dermis.bake.kit import bake_kit

    buffer = io.BytesIO()
    with tempfile.TemporaryDirectory(prefix="dermis-view-kit-") as folder:
        root = Path(folder) / "kit"
        bake_kit(profile_, root)
        with zipfile.ZipFile(buffer, "w") as archive:
            for path in sorted(p for p in root.rglob("*") if p.is_file()):
                info = zipfile.ZipInfo(f"kit/{path.relative_to(root).as_posix()}", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                archive.writestr(info, path.read_bytes())
    return buffer.getvalue()


def bundle(header: dict, textures) -> bytes:
    """The binary bake answer (see the module notes) from a plan header and its texture records."""
    parts, offset = [], 0
    described = []
    for description, record in zip(header["textures"], textures, strict=True):
        description = dict(description)
        if record.array is not None:
            data = np.ascontiguousarray(record.array, dtype="<f2").tobytes()
            description.update(offset=offset, bytes=len(data))
            parts.append(data)
            offset += len(data)
        described.append(description)
    text = json.dumps({**header, "textures": described}, separators=(",", ":")).encode()
    padding = b" " * (-(4 + len(text)) % 4)
    return struct.pack("<I", len(text) + len(padding)) + text + padding + b"".join(parts)


def _digest(data: bytes, file_name: str) -> str:
    """An upload's id: :data:`UPLOAD_PREFIX` and 12 hex digits of SHA-256 over its type and bytes."""
    import hashlib

    return UPLOAD_PREFIX + hashlib.sha256(_suffix(file_name).encode() + b"\0" + data).hexdigest()[:12]


def _suffix(file_name: str) -> str:
    return Path(file_name.replace("\\", "/")).suffix.lower()


def _display_name(file_name: str) -> str:
    """The stem of an uploaded file's name, printable and at most 64 characters (shown, never opened)."""
    stem = Path(file_name.replace("\\", "/")).stem
    return "".join(c if c.isprintable() else "_" for c in stem)[:64] or "upload"


class SceneView:
    """One scene a server shows: the :class:`~dermis.render.scene.Scene`, its meshes (built once)
    and its bounding sphere.

    Parameters
    ----------
    scene : str, Path or Scene
        As :func:`dermis.render.scene.load_scene` takes.
    mesh_cache : dict, optional
        Object index -> its meshes, for objects whose meshes are made already (an upload's).
    texture_cache : collections.OrderedDict, optional
        The textures baked for every scene of a server (keyed by profile, not by scene).
    """

    def __init__(self, scene, mesh_cache: dict | None = None, texture_cache: OrderedDict | None = None):
        from dermis.render.scene import load_scene

        self.scene = load_scene(scene)
        self.mesh_cache: dict = {} if mesh_cache is None else mesh_cache
        self.texture_cache: OrderedDict = OrderedDict() if texture_cache is None else texture_cache
        header, recorder = self.plan(defaults(self.scene) | {"size": 16})
        self.meshes = recorder.meshes
        self.centre, self.radius = header["centre"], header["radius"]

    def plan(self, options: dict, uploads=None):
        from dermis.render.pipeline import MODES
        from dermis.view.plan import frame_plan

        scene = self.scene.with_settings(
            sss_width=options["sss_width"],
            sss_taps=options["sss_taps"],
            sss_kernel=options["sss_kernel"],
            curvature=options["curvature"],
        )
        if scene.lights:
            from dataclasses import replace

            key_light = replace(scene.lights[0], shadows=options["shadows"])
            scene = replace(scene, lights=(key_light, *scene.lights[1:]))
        return frame_plan(
            scene,
            options["size"],
            options["size"],
            build_profile(options, uploads),
            MODES,
            options["translucency"],
            options["probe"],
            options["lut_geometry"],
            self.mesh_cache,
            self.texture_cache,
        )

    def scene_json(self, profiles: list[str], parameters: dict) -> dict:
        """What ``GET /api/scene`` answers, with ``profiles`` the selectable profiles and
        ``parameters`` their adjustable parameters."""
        from dermis.render.pipeline import LUT_GEOMETRIES, MODES
        from dermis.render.scene import CURVATURE_SOURCES, SSS_KERNELS, SSS_TAPS
        from dermis.shaders.codes import PROBE_MODES

        scene = self.scene
        camera = scene.camera
        return {
            "name": scene.name,
            "camera": {
                "position": list(camera.position),
                "target": list(camera.target),
                "up": list(camera.up),
                "fov_y": camera.fov_y,
                "near": camera.near,
                "far": camera.far,
            },
            "lights": [
                {
                    "type": light.type,
                    "direction": list(light.direction),
                    "position": list(light.position),
                    "color": list(light.color),
                    "intensity": light.intensity,
                    "shadows": light.shadows,
                    "cone": list(light.cone),
                }
                for light in scene.lights
            ],
            "exposure": scene.settings.exposure,
            "centre": self.centre,
            "radius": self.radius,
            "meshes": len(self.meshes),
            "modes": list(MODES),
            "profiles": profiles,
            "profile_parameters": parameters,
            "lut_geometries": list(LUT_GEOMETRIES),
            "probes": list(PROBE_MODES) if scene.probe is not None else ["none"],
            "sss_taps": list(SSS_TAPS),
            "sss_kernels": list(SSS_KERNELS),
            "curvature_sources": list(CURVATURE_SOURCES),
            "ranges": {
                "size": SIZE_RANGE,
                "sss_width": sss_width_range(scene),
                "variance_scale": VARIANCE_SCALE_RANGE,
                "burley_d": BURLEY_D_RANGE,
            },
            "defaults": defaults(scene),
        }


def _uploaded_toml(data: bytes, file_name: str):
    """The Scene of an uploaded TOML file, which may name no file on the server."""
    from dermis.io.reading import decode_input_text, parse_toml
    from dermis.render.scene import scene_from_dict

    source = f"scene {_display_name(file_name)}.toml"
    document = parse_toml(decode_input_text(data, "scene file", source), source)
    objects = document.get("objects", [])
    lights = document.get("lights", [])
    if isinstance(objects, list) and len(objects) > UPLOAD_MAX_OBJECTS:
        raise DermisError(
            f"{source}: {len(objects)} objects, more than an uploaded scene may have ({UPLOAD_MAX_OBJECTS})"
        )
    if isinstance(lights, list) and len(lights) > UPLOAD_MAX_LIGHTS:
        raise DermisError(f"{source}: {len(lights)} lights, more than an uploaded scene may have ({UPLOAD_MAX_LIGHTS})")
    for item in objects if isinstance(objects, list) else []:
        mesh = item.get("mesh", "sphere") if isinstance(item, dict) else "sphere"
        if mesh not in UPLOAD_BUILTIN_MESHES:
            raise DermisError(
                f"{source}: an uploaded scene can use only the built-in meshes ({', '.join(UPLOAD_BUILTIN_MESHES)}), "
                f"not {str(mesh)[:60]!r}; upload the mesh file itself, or start dermis view with the scene"
            )
    probe = document.get("probe")
    if isinstance(probe, dict) and "environment" in probe:
        raise DermisError(
            f"{source}: an uploaded scene cannot name an environment map file; give probe.sh, or start dermis view "
            "with the scene"
        )
    return scene_from_dict(document, _display_name(file_name), None)


def _built_meshes(scene) -> dict:
    """Object index -> meshes of an uploaded TOML scene, refused past :data:`UPLOAD_MAX_VERTICES`."""
    from dermis.render.gpu import build_meshes

    meshes, vertices = {}, 0
    for index, item in enumerate(scene.objects):
        meshes[index] = build_meshes(item, None)
        vertices += sum(len(mesh.positions) for mesh in meshes[index])
        if vertices > UPLOAD_MAX_VERTICES:
            raise DermisError(
                f"scene {scene.name}: its meshes have more than {UPLOAD_MAX_VERTICES} vertices; use fewer segments"
            )
    return meshes


class ViewState:
    """What a server shows: the scene it was started with, the uploaded profiles and scenes (the
    last few, in memory), the textures baked for them and the cache of baked bundles."""

    def __init__(self, scene):
        self.texture_cache: OrderedDict = OrderedDict()
        self.base = SceneView(scene, texture_cache=self.texture_cache)
        self.scenes: OrderedDict = OrderedDict()  # upload id -> SceneView
        self.profiles: OrderedDict = OrderedDict()  # upload id -> Profile
        self.cache: OrderedDict = OrderedDict()
        # One bake or upload parse at a time (the bundle and texture caches are touched only under it).
        self.lock = asyncio.Lock()
        # The uploads' stores are read on the event loop and changed in worker threads: every
        # access holds this (briefly; never while parsing or baking).
        self.mutex = threading.Lock()
        self.bakes = 0  # bundles baked (cache misses), for the tests and the benchmark

    # The started scene, as before uploads existed (the tests and the benchmark read these).
    @property
    def scene(self):
        return self.base.scene

    @property
    def meshes(self):
        return self.base.meshes

    @property
    def mesh_cache(self):
        return self.base.mesh_cache

    def view(self, scene_id: str | None) -> SceneView:
        """The started scene (``None``) or a held upload.

        Raises
        ------
        DermisError
            For an id that is not held.
        """
        if scene_id is None:
            return self.base
        with self.mutex:
            if scene_id in self.scenes:
                self.scenes.move_to_end(scene_id)
                return self.scenes[scene_id]
        raise DermisError(
            f"uploaded scene {scene_id[:40]!r} is no longer held (the server keeps the last "
            f"{UPLOADED_SCENES_KEPT}); upload it again"
        )

    def uploaded_profiles(self) -> dict:
        """A snapshot of the uploaded profiles held: id -> Profile."""
        with self.mutex:
            return dict(self.profiles)

    def profile_names(self) -> list[str]:
        """Every selectable profile: the registered ones, then the uploads held, oldest first."""
        from dermis.profiles import REGISTRY

        return [*REGISTRY, *self.uploaded_profiles()]

    def plan(self, options: dict, scene_id: str | None = None):
        return self.view(scene_id).plan(options, self.uploaded_profiles())

    def bake(self, options: dict, scene_id: str | None = None) -> bytes:
        key = json.dumps([scene_id, options], sort_keys=True)
        if key in self.cache:
            self.cache.move_to_end(key)
            return self.cache[key]
        with self.mutex:
            if options["profile"] in self.profiles:
                self.profiles.move_to_end(options["profile"])
        header, recorder = self.plan(options, scene_id)
        header["options"] = options
        data = bundle(header, recorder.textures)
        self.bakes += 1
        self.cache[key] = data
        while len(self.cache) > CONSTANT_CACHE_ENTRIES:
            self.cache.popitem(last=False)
        return data

    def scene_json(self, scene_id: str | None = None) -> dict:
        from dermis.profiles import REGISTRY

        uploads = self.uploaded_profiles()
        names = [*REGISTRY, *uploads]
        parameters = {name: profile_parameters(name, uploads) for name in names}
        return self.view(scene_id).scene_json(names, parameters)

    def add_profile(self, data: bytes, file_name: str) -> dict:
        """Parse an uploaded profile file (``.json`` or ``.csv``) and hold it.

        Parameters
        ----------
        data : bytes
            The file's content (at most :data:`PROFILE_UPLOAD_MAX_BYTES`, checked by the route).
        file_name : str
            The file's name: its suffix picks the parser; it is never opened.

        Returns
        -------
        dict
            ``id`` (``profile=<id>`` selects it; the same file gives the same id), ``name``,
            ``kind``, ``parameters`` (as :func:`profile_parameters`) and ``profiles`` (every
            selectable profile now). The oldest upload past :data:`UPLOADED_PROFILES_KEPT` is
            dropped.

        Raises
        ------
        DermisError
            For another suffix or a file every ``--profile`` option would refuse.
        """
        from dermis.profiles.registry import profile_from_bytes

        upload_id = _digest(data, file_name)
        with self.mutex:
            profile_ = self.profiles.get(upload_id)
        if profile_ is None:
            profile_ = profile_from_bytes(data, file_name)
        with self.mutex:
            self.profiles[upload_id] = profile_
            self.profiles.move_to_end(upload_id)
            while len(self.profiles) > UPLOADED_PROFILES_KEPT:
                self.profiles.popitem(last=False)
        return {
            "id": upload_id,
            "name": profile_.name or _display_name(file_name),
            "kind": profile_.to_dict()["kind"],
            "parameters": profile_parameters(upload_id, {upload_id: profile_}),
            "profiles": self.profile_names(),
        }

    def add_scene(self, data: bytes, file_name: str) -> dict:
        """Parse an uploaded scene (``.toml``) or mesh (``.glb``, ``.gltf``, ``.obj``) and hold it.

        A mesh is framed as ``dermis view`` frames a mesh file; a TOML scene may use the built-in
        meshes only and name no file. Limits: :data:`UPLOAD_MAX_OBJECTS`, :data:`UPLOAD_MAX_LIGHTS`,
        :data:`UPLOAD_MAX_VERTICES` and :data:`UPLOAD_MAX_TEXELS`.

        Returns
        -------
        dict
            ``id`` (``scene=<id>`` selects it) and ``scene`` (what ``/api/scene`` answers for it).
            The oldest upload past :data:`UPLOADED_SCENES_KEPT` is dropped, with its meshes,
            its cached bundles and its textures.

        Raises
        ------
        DermisError
            For another suffix, a malformed file, a file name in a TOML scene, or past a limit.
        """
        from dermis.render.meshes import load_mesh_bytes
        from dermis.render.scene import framing_scene

        upload_id = _digest(data, file_name)
        with self.mutex:
            held = upload_id in self.scenes
        if not held:
            suffix = _suffix(file_name)
            if suffix == ".toml":
                scene = _uploaded_toml(data, file_name)
                meshes = _built_meshes(scene)
            elif suffix in (".glb", ".gltf", ".obj"):
                name = _display_name(file_name)
                loaded = load_mesh_bytes(
                    data, f"{name}{suffix}", max_vertices=UPLOAD_MAX_VERTICES, max_texels=UPLOAD_MAX_TEXELS
                )
                scene = framing_scene(loaded, name, f"{name}{suffix} (uploaded)")
                meshes = {0: loaded}
            else:
                raise DermisError(
                    f"a scene upload is a .toml scene or a .glb, .gltf or .obj mesh, got {file_name[:60]!r}"
                )
            view = SceneView(scene, meshes, self.texture_cache)
            with self.mutex:
                self.scenes[upload_id] = view
                dropped = [self.scenes.popitem(last=False) for _ in range(len(self.scenes) - UPLOADED_SCENES_KEPT)]
            for item in dropped:
                self._drop_scene(*item)
        return {"id": upload_id, "scene": self.scene_json(upload_id)}

    def _drop_scene(self, scene_id: str, view: SceneView) -> None:
        """Forget a scene's bundles and the textures keyed by its meshes (a later mesh may reuse
        a dropped one's ``id``, which keys its texture maps)."""
        for key in [k for k in self.cache if json.loads(k)[0] == scene_id]:
            del self.cache[key]
        mesh_ids = {id(mesh) for meshes in view.mesh_cache.values() for mesh in meshes}
        for key in [k for k in self.texture_cache if isinstance(k, tuple) and k[0] == "map" and k[-1] in mesh_ids]:
            del self.texture_cache[key]


#: The Host header names a server bound to loopback answers to (with or without a port).
LOOPBACK_HOST_NAMES = ("127.0.0.1", "localhost", "[::1]")


def host_name(header: bytes) -> str:
    """The name part of a Host header value: ``127.0.0.1:8765`` -> ``127.0.0.1``, ``[::1]:80`` -> ``[::1]``."""
    value = header.decode("latin-1").strip().lower()
    if value.startswith("["):
        return value[: value.find("]") + 1] if "]" in value else value
    return value.rsplit(":", 1)[0] if value.count(":") == 1 else value


class HostCheck:
    """ASGI middleware: refuses (400, JSON) a request whose Host header is not one of ``allowed``.

    A server on loopback is reachable from this machine's browser only, but a web page from elsewhere can
    still make the browser send requests to it under a name that resolves to 127.0.0.1 (DNS rebinding);
    such requests carry that foreign name in Host, so answering only loopback names closes that door.

    Parameters
    ----------
    app
        The ASGI application.
    allowed : sequence of str
        Lower-case host names, without a port (IPv6 literals in brackets).
    """

    def __init__(self, app, allowed=LOOPBACK_HOST_NAMES):
        self.app, self.allowed = app, frozenset(allowed)

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        from starlette.responses import JSONResponse

        header = dict(scope.get("headers") or []).get(b"host", b"")
        if host_name(header) not in self.allowed:
            shown = header.decode("latin-1")[:60]
            refusal = JSONResponse(
                {"error": f"Host {shown!r} is not this server's name; open it as http://127.0.0.1:<port>/"},
                status_code=400,
            )
            return await refusal(scope, receive, send)
        return await self.app(scope, receive, send)


class BodyLimit:
    """ASGI middleware: refuses (413) a request whose body is larger than its path's limit.

    Parameters
    ----------
    app
        The ASGI application.
    limit : int
        Bytes, for every path not in ``limits``.
    limits : dict, optional
        Path -> bytes, for the routes that take a body.
    """

    def __init__(self, app, limit: int = CONSTANT_MAX_BODY_BYTES, limits: dict | None = None):
        self.app, self.limit, self.limits = app, limit, dict(limits or {})

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        from starlette.responses import JSONResponse

        limit = self.limits.get(scope.get("path", ""), self.limit)
        headers = dict(scope.get("headers") or [])
        length = headers.get(b"content-length")
        too_big = JSONResponse({"error": f"request bodies here are limited to {limit} bytes"}, status_code=413)
        if length is not None and (not length.isdigit() or int(length) > limit):
            return await too_big(scope, receive, send)
        received = 0

        async def limited():
            nonlocal received
            message = await receive()
            received += len(message.get("body", b""))
            if received > limit:
                raise DermisError("request body too large")
            return message

        try:
            return await self.app(scope, limited, send)
        except DermisError:
            return await too_big(scope, receive, send)


def create_app(scene="sphere", allowed_hosts=None):
    """The Starlette application serving ``scene`` (a built-in name, a TOML or mesh file, or a Scene).

    ``allowed_hosts``: the Host header names answered (see :class:`HostCheck`); None answers any, as a
    server bound to a network address must (the CLI passes :data:`LOOPBACK_HOST_NAMES` on loopback).
    """
    from starlette.applications import Starlette
    from starlette.concurrency import run_in_threadpool
    from starlette.exceptions import HTTPException
    from starlette.middleware import Middleware
    from starlette.requests import ClientDisconnect
    from starlette.responses import JSONResponse, Response
    from starlette.routing import Route

    from dermis.view.deadlines import BODY_SECONDS, read_body
    from dermis.view.origin import SameOrigin

    state = ViewState(scene)
    folder = resources.files("dermis.view").joinpath("assets")
    assets = {name: folder.joinpath(name).read_bytes() for name in ASSETS}
    lil_gui = _lil_gui_path()
    lil_gui_bytes = lil_gui.read_bytes() if lil_gui.is_file() else None

    def error(message: str, status: int = 400) -> JSONResponse:
        return JSONResponse({"error": message}, status_code=status)

    async def index(request):
        return Response(assets["index.html"], media_type=_CONTENT_TYPES[".html"], headers={"Cache-Control": "no-store"})

    async def asset(request):
        name = request.path_params["name"]
        if name not in assets:
            return error("not found", 404)
        return Response(assets[name], media_type=_CONTENT_TYPES[Path(name).suffix])

    async def library(request):
        if lil_gui_bytes is None:
            return error("lil-gui is not installed (run scripts/setup.sh)", 404)
        return Response(lil_gui_bytes, media_type="text/javascript")

    def scene_and_query(request):
        """(scene id or None, the other query items): ``scene`` may be given once."""
        if len(request.url.query) > CONSTANT_MAX_QUERY:
            raise DermisError(f"query strings are limited to {CONSTANT_MAX_QUERY} characters")
        items = list(request.query_params.multi_items())
        scenes = [value for key, value in items if key == "scene"]
        if len(scenes) > 1:
            raise DermisError("parameter 'scene' given twice")
        return (scenes[0] if scenes else None), [(k, v) for k, v in items if k != "scene"]

    async def scene_info(request):
        try:
            scene_id, rest = scene_and_query(request)
            if rest:
                raise DermisError(f"unknown parameter {rest[0][0][:40]!r}; /api/scene takes scene only")
            return JSONResponse(state.scene_json(scene_id))
        except DermisError as exc:
            return error(str(exc))

    async def mesh(request):
        try:
            scene_id, rest = scene_and_query(request)
            if rest:
                raise DermisError(f"unknown parameter {rest[0][0][:40]!r}; /api/mesh takes scene only")
            view = state.view(scene_id)
        except DermisError as exc:
            return error(str(exc))
        index = int(request.path_params["index"]) if _INTEGER.fullmatch(request.path_params["index"]) else -1
        if not 0 <= index < len(view.meshes):
            return error(f"no mesh {request.path_params['index'][:20]!r}; the scene has {len(view.meshes)}", 404)
        item, part = view.meshes[index], request.path_params["part"]
        if part not in ("vertices", "indices"):
            return error("not found", 404)
        if part == "vertices":
            data = np.ascontiguousarray(item.interleaved(), dtype="<f4").tobytes()
        else:
            data = np.ascontiguousarray(item.indices, dtype="<u4").tobytes()
        return Response(data, media_type="application/octet-stream")

    async def bake(request):
        try:
            scene_id, rest = scene_and_query(request)
            options = bake_options(rest, state.view(scene_id).scene, state.uploaded_profiles())
        except DermisError as exc:
            return error(str(exc))
        async with state.lock:
            try:
                data = await run_in_threadpool(state.bake, options, scene_id)
            except DermisError as exc:
                return error(str(exc))
        return Response(data, media_type="application/octet-stream", headers={"Cache-Control": "no-store"})

    async def kit(request):
        try:
            scene_id, rest = scene_and_query(request)
            uploads = state.uploaded_profiles()
            options = bake_options(rest, state.view(scene_id).scene, uploads)
            profile_ = build_profile(options, uploads)
        except DermisError as exc:
            return error(str(exc))
        async with state.lock:
            try:
                data = await run_in_threadpool(kit_zip, profile_)
            except DermisError as exc:
                return error(str(exc))
        name = "".join(c if c.isalnum() or c in "-_" else "_" for c in options["profile"])
        return Response(
            data,
            media_type="application/zip",
            headers={"Content-Disposition": f'attachment; filename="dermis-kit-{name}.zip"'},
        )

    uploads_at_once = asyncio.Semaphore(CONSTANT_UPLOADS_AT_ONCE)

    def upload(add):
        async def route(request):
            items = list(request.query_params.multi_items())
            if len(request.url.query) > CONSTANT_MAX_QUERY or [k for k, _ in items] != ["name"]:
                return error("an upload takes one query parameter, name=<the file's name>")
            name = items[0][1]
            if not 0 < len(name) <= 255:
                return error("name (the uploaded file's name) must have 1 to 255 characters")
            # Bodies are read a few at a time: each is held in memory until it is parsed.
            try:
                async with uploads_at_once:
                    data = await read_body(request)
            except ClientDisconnect:  # nobody is left to answer
                return Response(status_code=400)
            if data is None:
                return error(f"the upload's body did not arrive within {BODY_SECONDS:g} s", 408)
            async with state.lock:
                try:
                    return JSONResponse(await run_in_threadpool(add, data, name))
                except DermisError as exc:
                    return error(str(exc))

        return route

    async def not_found(request, exc):
        return error("not found" if exc.status_code == 404 else str(exc.detail), exc.status_code)

    routes = [
        Route("/", index),
        Route("/assets/{name}", asset),
        Route("/lib/lil-gui.js", library),
        Route("/api/scene", scene_info),
        Route("/api/mesh/{index}/{part:str}", mesh),
        Route("/api/bake", bake),
        Route("/api/kit", kit),
        Route("/api/upload/profile", upload(state.add_profile), methods=["POST"]),
        Route("/api/upload/scene", upload(state.add_scene), methods=["POST"]),
    ]
    limits = {"/api/upload/profile": PROFILE_UPLOAD_MAX_BYTES, "/api/upload/scene": SCENE_UPLOAD_MAX_BYTES}
    app = Starlette(
        routes=routes,
        # Outermost first: a foreign Host, then a foreign origin, are refused before any body is read.
        middleware=([Middleware(HostCheck, allowed=allowed_hosts)] if allowed_hosts is not None else [])
        + [Middleware(SameOrigin), Middleware(BodyLimit, limits=limits)],
        exception_handlers={HTTPException: not_found},
    )
    app.state.view = state
    return app


def listen(host: str, port: int):
    """A listening TCP socket on ``host``:``port`` (0: any free port) for :func:`serve`.

    Raises
    ------
    OSError
        When the address cannot be bound (in use, not this machine's, no permission).
    """
    import socket

    listener = socket.create_server((host, port))
    # asyncio sets TCP_NODELAY only on sockets whose protocol number says TCP, and create_server's
    # (like the connections accepted from it) say 0; without it a short answer's last segment waits
    # for the client's delayed acknowledgement (40 ms on Linux). Accepted sockets inherit this.
    listener.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return listener


def server_config(app):
    """Uvicorn's configuration for ``app``: quiet, with :mod:`dermis.view.deadlines`' limits."""
    import uvicorn

    from dermis.view.deadlines import CONNECTIONS_MAX, header_deadline_protocol

    return uvicorn.Config(
        app,
        log_level="warning",
        access_log=False,
        http=header_deadline_protocol(),
        limit_concurrency=CONNECTIONS_MAX,
    )


def serve(app, listener) -> None:
    """Run ``app`` with Uvicorn on an already bound socket until SIGINT or SIGTERM.

    Uvicorn finishes the requests in flight, then re-raises the signal it caught, so the caller's
    own handling (the CLI's exit code 130 or 143) follows.
    """
    import uvicorn

    server = uvicorn.Server(server_config(app))
    try:
        server.run(sockets=[listener])
    finally:
        listener.close()
