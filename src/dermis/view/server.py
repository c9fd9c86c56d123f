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

A bad parameter gets HTTP 400 with ``{"error": "..."}``; request bodies are refused past
:data:`CONSTANT_MAX_BODY_BYTES` (413). Bundles are kept in a small LRU cache
(:data:`CONSTANT_CACHE_ENTRIES`), and at most one bake runs at a time, so many concurrent requests
queue instead of multiplying the memory and CPU in use.
"""

from __future__ import annotations

import asyncio
import json
import struct
from collections import OrderedDict
from importlib import resources
from pathlib import Path

import numpy as np

from dermis.errors import DermisError

#: Largest request body, bytes (no route takes one; a client sending more is cut off).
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

ASSETS = ("index.html", "app.js", "replay.js", "style.css")
_CONTENT_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript", ".css": "text/css"}


def _lil_gui_path() -> Path:
    return Path(str(resources.files("dermis.view"))) / "js" / "node_modules" / "lil-gui" / "dist" / "lil-gui.esm.js"


def _flag(value: str, name: str) -> bool:
    if value in ("1", "true"):
        return True
    if value in ("0", "false"):
        return False
    raise DermisError(f"{name} must be 0/1 or true/false, got {value[:40]!r}")


def _number(value: str, name: str, low: float, high: float, integer: bool = False):
    try:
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
        "translucency": False,
        "probe": "none",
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


def profile_parameters(name: str) -> dict:
    """The adjustable parameters of a registered profile and their values (empty if none)."""
    from dermis.profiles import profile

    data = profile(name).to_dict()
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


def build_profile(options: dict):
    """The registered profile of ``options`` with its adjusted parameters applied."""
    from dermis.profiles import from_dict, profile

    base = profile(options["profile"])
    if options["variance_scale"] is None and options["burley_d"] is None:
        return base
    data = base.to_dict()
    if options["variance_scale"] is not None:
        data["variances_mm2"] = [v * options["variance_scale"] for v in data["variances_mm2"]]
    if options["burley_d"] is not None:
        data["shape_distance_mm"] = list(options["burley_d"])
    data["name"] = f"{data['name']} (adjusted)"
    return from_dict(data)


def bake_options(query, scene) -> dict:
    """Checked bake parameters from a query mapping (strings); unknown or repeated keys refused.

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
    items = list(query.multi_items()) if hasattr(query, "multi_items") else list(query.items())
    seen = set()
    for key, value in items:
        if key in seen:
            raise DermisError(f"parameter {key[:40]!r} given twice")
        seen.add(key)
        if key == "profile":
            if value not in REGISTRY:
                raise DermisError(f"unknown profile {value[:40]!r}; use one of {', '.join(REGISTRY)}")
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
    adjustable = profile_parameters(options["profile"])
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


class ViewState:
    """The scene a server shows, its mesh buffers and the cache of baked bundles."""

    def __init__(self, scene):
        from dermis.render.scene import load_scene

        self.scene = load_scene(scene)
        self.mesh_cache: dict = {}
        self.texture_cache: OrderedDict = OrderedDict()
        self.cache: OrderedDict = OrderedDict()
        self.lock = asyncio.Lock()
        self.bakes = 0  # bundles baked (cache misses), for the tests and the benchmark
        header, recorder = self.plan(defaults(self.scene) | {"size": 16})
        self.meshes = recorder.meshes
        self.centre, self.radius = header["centre"], header["radius"]

    def plan(self, options: dict):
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
            build_profile(options),
            MODES,
            options["translucency"],
            options["probe"],
            options["lut_geometry"],
            self.mesh_cache,
            self.texture_cache,
        )

    def bake(self, options: dict) -> bytes:
        key = json.dumps(options, sort_keys=True)
        if key in self.cache:
            self.cache.move_to_end(key)
            return self.cache[key]
        header, recorder = self.plan(options)
        header["options"] = options
        data = bundle(header, recorder.textures)
        self.bakes += 1
        self.cache[key] = data
        while len(self.cache) > CONSTANT_CACHE_ENTRIES:
            self.cache.popitem(last=False)
        return data

    def scene_json(self) -> dict:
        from dermis.profiles import REGISTRY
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
            "profiles": list(REGISTRY),
            "profile_parameters": {name: profile_parameters(name) for name in REGISTRY},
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


class BodyLimit:
    """ASGI middleware: refuses (413) a request whose body is larger than ``limit`` bytes."""

    def __init__(self, app, limit: int = CONSTANT_MAX_BODY_BYTES):
        self.app, self.limit = app, limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        from starlette.responses import JSONResponse

        headers = dict(scope.get("headers") or [])
        length = headers.get(b"content-length")
        too_big = JSONResponse({"error": f"request bodies are limited to {self.limit} bytes"}, status_code=413)
        if length is not None and (not length.isdigit() or int(length) > self.limit):
            return await too_big(scope, receive, send)
        received = 0

        async def limited():
            nonlocal received
            message = await receive()
            received += len(message.get("body", b""))
            if received > self.limit:
                raise DermisError("request body too large")
            return message

        try:
            return await self.app(scope, limited, send)
        except DermisError:
            return await too_big(scope, receive, send)


def create_app(scene="sphere"):
    """The Starlette application serving ``scene`` (a built-in name, a TOML or mesh file, or a Scene)."""
    from starlette.applications import Starlette
    from starlette.concurrency import run_in_threadpool
    from starlette.exceptions import HTTPException
    from starlette.middleware import Middleware
    from starlette.responses import JSONResponse, Response
    from starlette.routing import Route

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

    async def scene_info(request):
        return JSONResponse(state.scene_json())

    async def mesh(request):
        try:
            index = int(request.path_params["index"]) if request.path_params["index"].isdigit() else -1
        except ValueError:
            return error("a mesh index is an integer", 404)
        if not 0 <= index < len(state.meshes):
            return error(f"no mesh {index}; the scene has {len(state.meshes)}", 404)
        item, part = state.meshes[index], request.path_params["part"]
        if part not in ("vertices", "indices"):
            return error("not found", 404)
        if part == "vertices":
            data = np.ascontiguousarray(item.interleaved(), dtype="<f4").tobytes()
        else:
            data = np.ascontiguousarray(item.indices, dtype="<u4").tobytes()
        return Response(data, media_type="application/octet-stream")

    async def bake(request):
        if len(request.url.query) > CONSTANT_MAX_QUERY:
            return error(f"query strings are limited to {CONSTANT_MAX_QUERY} characters")
        try:
            options = bake_options(request.query_params, state.scene)
        except DermisError as exc:
            return error(str(exc))
        async with state.lock:
            try:
                data = await run_in_threadpool(state.bake, options)
            except DermisError as exc:
                return error(str(exc))
        return Response(data, media_type="application/octet-stream", headers={"Cache-Control": "no-store"})

    async def kit(request):
        if len(request.url.query) > CONSTANT_MAX_QUERY:
            return error(f"query strings are limited to {CONSTANT_MAX_QUERY} characters")
        try:
            options = bake_options(request.query_params, state.scene)
            profile_ = build_profile(options)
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
    ]
    app = Starlette(
        routes=routes,
        middleware=[Middleware(BodyLimit)],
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


def serve(app, listener) -> None:
    """Run ``app`` with Uvicorn on an already bound socket until SIGINT or SIGTERM.

    Uvicorn finishes the requests in flight, then re-raises the signal it caught, so the caller's
    own handling (the CLI's exit code 130 or 143) follows.
    """
    import uvicorn

    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", access_log=False))
    try:
        server.run(sockets=[listener])
    finally:
        listener.close()
