"""Scenes: camera, lights, objects, probe and render settings, from a small TOML file.

Units are millimetres for every length and degrees for every angle. Axes are right-handed; the
camera looks from ``position`` to ``target`` with ``up`` (default +Y) up, as OpenGL's look-at; SH
probes use dermis.sh's convention (+Y up). Colours are linear Rec.709. A scene file (TOML, read
with :mod:`tomllib`) looks like::

    [camera]
    position = [0.0, 0.0, 60.0]     # mm
    target = [0.0, 0.0, 0.0]
    up = [0.0, 1.0, 0.0]
    fov_y = 20.0                    # degrees, vertical
    near = 1.0                      # mm
    far = 1000.0

    [[lights]]
    type = "directional"            # "directional", "spot" or "point"
    direction = [-1.0, 0.0, -0.3]   # where the light points (directional, spot)
    position = [0.0, 0.0, 0.0]      # mm (spot, point)
    color = [1.0, 1.0, 1.0]         # linear
    intensity = 1.0                 # directional: scale; spot/point: at 1 mm, falls off as 1/d^2
    shadows = false
    cone = [20.0, 30.0]             # spot inner and outer half-angles, degrees
    radius = 10.0                   # mm (spot, point): the emitting disc's or sphere's radius
    angular_diameter = 0.53         # degrees (directional): the source's size seen from the scene

    [[objects]]
    mesh = "sphere"                 # built-in "sphere", "slab", "plane", "face", "head", or a .gltf/.glb/.obj path
    radius = 5.0                    # shape parameters (see dermis.render.meshes)
    position = [0.0, 0.0, 0.0]      # mm, translation
    albedo = [0.8, 0.52, 0.42]      # linear; an emitter's radiance
    kind = "skin"                   # "skin" (SSS), "emitter" or "opaque" (Lambert, no SSS)
    albedo_from_profile = true      # skin: a profile with a colour (A < 1) sets the albedo (dermis.render.albedo)

    [material]                      # skin material, see dermis.shaders.material
    roughness = 0.3

    [probe]                         # one SH light probe (order 2): the sum of what is given
    position = [0.0, 0.0, 0.0]      # where it sees the scene's emitter spheres from
    environment = "sky.exr"         # optional: equirect or cube map (.exr/.hdr/.npy), +Y up, or a
                                    # shipped one: "studio", "city", "apartment" (dermis/data/environments)
    intensity = 1.0                 # multiplies the environment's radiance
    rotation = 0.0                  # degrees about +Y (+Z towards +X) the environment is turned by
    window = "none"                 # "hann" or "lanczos": damp band-2 ringing (dermis.sh.windowing);
                                    # a bright, small source rings below zero behind the object
    sh = [[...], ...]               # optional: 9 x 3 radiance coefficients (dermis.sh order)

    [render]
    exposure = 0.0                  # EV
    background = [0.0, 0.0, 0.0]    # linear radiance
    curvature = "vertex"            # or "derivatives"
    sss_taps = 25                   # 11, 17 or 25 (ssss mode)
    sss_kernel = "profile"          # "profile": weights from the surface (3-D distances, the profile's
                                    # 1-D marginal); "jimenez2015": SeparableSSS.h's kernel and lerp
    sss_width = 1.0                 # kernel offset scale, 1 = the profile's own mm
    follow_surface = 1.0            # jimenez2015 only: times SeparableSSS.h's own strength
    translucency_scale = 1.0
    shadow_map_size = 1024
    penumbra = true                 # Penner's penumbra scattering of shadow edges on skin
    translucency = false            # the scene's default for the translucency option
    probe = "none"                  # the scene's default probe mode: "none", "lambert" or "skin-zh"

Light sizes make shadows soft (percentage-closer soft shadows, Fernando 2005): the penumbra's
width on a receiver d_r from the light behind an occluder d_b from it is 2 radius (d_r - d_b) / d_b
for spot and point lights and 2 tan(angular_diameter / 2) (d_r - d_b) for directional lights.
The defaults are physical: a 10 mm radius (a small lamp's bulb or LED array) and 0.53 degrees
(the sun seen from the Earth). ``radius = 0`` or ``angular_diameter = 0`` gives the hardest
shadow the map resolves. ``penumbra`` applies in the pre-integrated modes ``preintegrated`` and
``preintegrated_normal_blur`` (Penner & Borshukov 2011), where it scatters the soft shadow's edge
with the profile (dermis.bake.penumbra); the screen-space SSS modes scatter shadow edges with the
rest of the light, and ``lambert`` and ``ue4_preintegrated`` keep the unscattered soft shadow.

Built-in scenes (:data:`BUILTIN_SCENES`) ship as ``dermis/render/scenes/<name>.toml``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

import numpy as np

from dermis.errors import DermisError
from dermis.validation import (
    CLIP_MM,
    CLIP_RATIO_MAX,
    COORDINATE_MM,
    EXPOSURE_EV,
    FOV_DEG,
    LIGHT,
    RADIANCE,
    RADIUS_MM,
    REFLECTANCE,
    Range,
    describe,
    real,
    reals,
)

#: Largest magnitude of any other number in a scene (scales, widths): finite with float32 room.
SCENE_NUMBER_MAX = 1e6

#: Scenes shipped with dermis (``dermis render sphere``).
BUILTIN_SCENES = ("head", "head-backlit", "sphere", "ear", "probe-sphere", "face")

#: Environments shipped with dermis (``dermis/data/environments/<name>.exr``, CC0 from Poly Haven:
#: the folder's SOURCE.md), usable by name as ``probe.environment``.
BUILTIN_ENVIRONMENTS = ("studio", "city", "apartment")

LIGHT_TYPES = ("directional", "spot", "point")
OBJECT_KINDS = ("skin", "emitter", "opaque")
CURVATURE_SOURCES = ("vertex", "derivatives")
SSS_TAPS = (11, 17, 25)
#: Separable kernels: the profile's own (dermis.bake.kernel.kernel_from_profile) or the reference
#: SeparableSSS.h kernel with its strength and falloff (dermis.bake.kernel.bake_kernel).
SSS_KERNELS = ("profile", "jimenez2015")


@dataclass(frozen=True)
class Camera:
    position: tuple = (0.0, 0.0, 60.0)
    target: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 1.0, 0.0)
    fov_y: float = 20.0
    near: float = 1.0
    far: float = 1000.0


@dataclass(frozen=True)
class Light:
    type: str = "directional"
    direction: tuple = (0.0, 0.0, -1.0)
    position: tuple = (0.0, 0.0, 0.0)
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    shadows: bool = False
    cone: tuple = (20.0, 30.0)
    radius: float = 10.0
    angular_diameter: float = 0.53

    @property
    def size(self) -> float:
        """The shader's ``u_light_size``: diameter in mm (spot, point), or 2 tan(angular radius)
        (directional: mm of penumbra per mm between occluder and receiver)."""
        if self.type == "directional":
            return 2.0 * math.tan(math.radians(0.5 * self.angular_diameter))
        return 2.0 * self.radius


@dataclass(frozen=True)
class SceneObject:
    mesh: str = "sphere"
    position: tuple = (0.0, 0.0, 0.0)
    albedo: tuple = (0.8, 0.52, 0.42)
    kind: str = "skin"
    shape: dict = field(default_factory=dict)
    albedo_from_profile: bool = True


@dataclass(frozen=True)
class Emitter:
    """An emissive sphere seen by the probe: centre (mm), radius (mm), radiance (linear)."""

    position: tuple
    radius: float
    radiance: tuple


@dataclass(frozen=True)
class Probe:
    """An order-2 SH probe: emitter spheres seen from ``position``, plus an environment map file
    and/or explicit radiance coefficients (9 x 3), all added."""

    position: tuple = (0.0, 0.0, 0.0)
    environment: Path | None = None
    sh: tuple | None = None
    intensity: float = 1.0
    rotation: float = 0.0
    window: str = "none"


@dataclass(frozen=True)
class RenderSettings:
    exposure: float = 0.0
    background: tuple = (0.0, 0.0, 0.0)
    curvature: str = "vertex"
    sss_taps: int = 25
    sss_kernel: str = "profile"
    sss_width: float = 1.0
    follow_surface: float = 1.0
    translucency_scale: float = 1.0
    shadow_map_size: int = 1024
    penumbra: bool = True
    translucency: bool = False
    probe: str = "none"


@dataclass(frozen=True)
class Scene:
    """Everything a render needs besides the mode options; see the module docstring."""

    name: str
    camera: Camera
    lights: tuple[Light, ...]
    objects: tuple[SceneObject, ...]
    material: dict
    probe: Probe | None
    settings: RenderSettings
    folder: Path | None = None

    def with_settings(self, **changes) -> Scene:
        """A copy with some render settings replaced (validated)."""
        data = {**self.settings.__dict__, **changes}
        return replace(self, settings=_settings(data, self.name))

    def with_camera(self, **changes) -> Scene:
        """A copy with some camera fields replaced (validated like the scene file's)."""
        data = {**self.camera.__dict__, **{k: v for k, v in changes.items() if v is not None}}
        return replace(self, camera=_camera(data, self.name))

    def with_light_scale(self, factor: float) -> Scene:
        """A copy with every light's intensity multiplied by ``factor`` (>= 0)."""
        factor = _number(factor, "light intensity scale", 0.0, maximum=1e6)
        return replace(self, lights=tuple(replace(light, intensity=light.intensity * factor) for light in self.lights))

    def with_material(self, **overrides) -> Scene:
        """A copy with some skin material parameters replaced (validated)."""
        from dermis.shaders.material import material_values

        return replace(self, material=material_values({**self.material, **overrides}))

    @property
    def emitters(self) -> tuple[Emitter, ...]:
        """The emitter objects as spheres for the probe's SH projection."""
        result = []
        for item in self.objects:
            if item.kind == "emitter":
                if item.mesh != "sphere":
                    raise DermisError(f'scene {self.name}: emitters must be spheres (mesh = "sphere")')
                result.append(Emitter(item.position, float(item.shape.get("radius", 5.0)), item.albedo))
        return tuple(result)


def builtin_environment(name: str) -> Path:
    """The file of a shipped environment (one of :data:`BUILTIN_ENVIRONMENTS`)."""
    return Path(str(resources.files("dermis").joinpath("data", "environments", f"{name}.exr")))


def _vector(value, what: str, size: int = 3, bounds: Range = COORDINATE_MM) -> tuple:
    """``size`` real numbers, each in ``bounds`` (positions: +-1e6 mm), as a tuple of floats."""
    return tuple(float(v) for v in reals(value, what, bounds, shape=(size,)))


def _number(
    value, what: str, minimum: float | None = None, strict: bool = False, maximum: float = SCENE_NUMBER_MAX
) -> float:
    """A real number (dermis.validation's policy) in [minimum, maximum] ((minimum, ...] if strict)."""
    low = -SCENE_NUMBER_MAX if minimum is None else minimum
    return real(value, what, Range(low, maximum, low_open=strict))


def _check_keys(table: dict, allowed, what: str) -> None:
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise DermisError(f"{what}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(allowed))}")


def _camera(data: dict, where: str) -> Camera:
    _check_keys(data, Camera.__dataclass_fields__, f"{where} [camera]")
    camera = Camera(
        position=_vector(data.get("position", Camera.position), f"{where} camera.position"),
        target=_vector(data.get("target", Camera.target), f"{where} camera.target"),
        up=_vector(data.get("up", Camera.up), f"{where} camera.up"),
        fov_y=real(data.get("fov_y", Camera.fov_y), f"{where} camera.fov_y", FOV_DEG),
        near=real(data.get("near", Camera.near), f"{where} camera.near", CLIP_MM),
        far=real(data.get("far", Camera.far), f"{where} camera.far", CLIP_MM),
    )
    if not camera.near < camera.far <= camera.near * CLIP_RATIO_MAX:
        raise DermisError(
            f"{where}: camera needs near < far <= {CLIP_RATIO_MAX:g} near (depth precision), got near = "
            f"{camera.near:g} mm and far = {camera.far:g} mm"
        )
    view = np.subtract(camera.target, camera.position)
    if np.linalg.norm(view) < 1e-6:
        raise DermisError(f"{where}: camera.position and camera.target must be at least 1e-6 mm apart")
    up = np.asarray(camera.up)
    if np.linalg.norm(np.cross(view / np.linalg.norm(view), up)) < 1e-6 * max(float(np.linalg.norm(up)), 1e-300):
        raise DermisError(f"{where}: camera.up must be non-zero and not parallel to the view direction")
    return camera


def _light(data: dict, where: str) -> Light:
    _check_keys(data, Light.__dataclass_fields__, f"{where} [[lights]]")
    kind = data.get("type", "directional")
    if kind not in LIGHT_TYPES:
        raise DermisError(f"{where}: light type {kind!r} is not one of {', '.join(LIGHT_TYPES)}")
    direction = _vector(data.get("direction", Light.direction), f"{where} light.direction")
    if np.linalg.norm(direction) == 0:
        raise DermisError(f"{where}: light.direction must not be zero")
    cone = _vector(data.get("cone", Light.cone), f"{where} light.cone", 2)
    if not 0 <= cone[0] < cone[1] < 90:
        raise DermisError(f"{where}: spot cone must be [inner, outer] half-angles with 0 <= inner < outer < 90 degrees")
    shadows = data.get("shadows", False)
    if not isinstance(shadows, bool):
        raise DermisError(f"{where}: light.shadows must be true or false")
    if kind == "directional" and "radius" in data:
        raise DermisError(f"{where}: a directional light's size is angular_diameter (degrees), not radius")
    if kind != "directional" and "angular_diameter" in data:
        raise DermisError(f"{where}: a {kind} light's size is radius (mm), not angular_diameter")
    radius = _number(data.get("radius", Light.radius), f"{where} light.radius", 0.0)
    angular_diameter = _number(
        data.get("angular_diameter", Light.angular_diameter), f"{where} light.angular_diameter", 0.0
    )
    if angular_diameter >= 90.0:
        raise DermisError(f"{where}: light.angular_diameter must be below 90 degrees, got {angular_diameter}")
    if radius > 1e4:
        raise DermisError(f"{where}: light.radius must be at most 10000 mm, got {radius}")
    return Light(
        type=kind,
        direction=tuple(np.asarray(direction) / np.linalg.norm(direction)),
        position=_vector(data.get("position", Light.position), f"{where} light.position"),
        color=_vector(data.get("color", Light.color), f"{where} light.color", bounds=LIGHT),
        intensity=real(data.get("intensity", Light.intensity), f"{where} light.intensity", LIGHT),
        shadows=shadows,
        cone=cone,
        radius=radius,
        angular_diameter=angular_diameter,
    )


def _object(data: dict, where: str) -> SceneObject:
    common = {"mesh", "position", "albedo", "kind", "albedo_from_profile"}
    from_profile = data.get("albedo_from_profile", True)
    if not isinstance(from_profile, bool):
        raise DermisError(f"{where}: object.albedo_from_profile must be true or false")
    kind = data.get("kind", "skin")
    if kind not in OBJECT_KINDS:
        raise DermisError(f"{where}: object kind {kind!r} is not one of {', '.join(OBJECT_KINDS)}")
    mesh = data.get("mesh", "sphere")
    if not isinstance(mesh, str):
        raise DermisError(f"{where}: object mesh must be a name or a file path")
    shape = {key: value for key, value in data.items() if key not in common}
    allowed_shape = {
        "sphere": {"radius", "segments", "rings"},
        "plane": {"width", "height", "divisions"},
        "slab": {"width", "height", "thickness", "bend_radius", "divisions"},
        "face": set(),
        "head": set(),
    }.get(mesh, {"scale"})
    _check_keys(shape, allowed_shape, f"{where} object {mesh!r}")
    for key, value in shape.items():
        what = f"{where} object.{key}"
        if key in ("segments", "rings", "divisions"):
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 1024:
                raise DermisError(f"{what} must be an integer in 1..1024, got {value!r}")
        elif key == "thickness" and isinstance(value, list):
            if len(value) != 2:
                raise DermisError(f"{what} must be a number or [left, right] in mm")
            shape[key] = [_number(v, what, 0.0, strict=True, maximum=RADIUS_MM.high) for v in value]
        else:
            shape[key] = _number(value, what, 0.0, strict=True, maximum=RADIUS_MM.high)
    # A surface reflects at most what reaches it; an emitter's "albedo" is its radiance.
    albedo_range = LIGHT if kind == "emitter" else REFLECTANCE
    albedo = _vector(data.get("albedo", SceneObject.albedo), f"{where} object.albedo", bounds=albedo_range)
    return SceneObject(
        mesh,
        _vector(data.get("position", (0.0, 0.0, 0.0)), f"{where} object.position"),
        albedo,
        kind,
        shape,
        from_profile,
    )


def _settings(data: dict, where: str) -> RenderSettings:
    _check_keys(data, RenderSettings.__dataclass_fields__, f"{where} [render]")
    defaults = RenderSettings()
    curvature = data.get("curvature", defaults.curvature)
    if curvature not in CURVATURE_SOURCES:
        raise DermisError(f"{where}: render.curvature must be one of {', '.join(CURVATURE_SOURCES)}")
    taps = data.get("sss_taps", defaults.sss_taps)
    if isinstance(taps, bool) or not isinstance(taps, int) or taps not in SSS_TAPS:
        raise DermisError(f"{where}: render.sss_taps must be one of {', '.join(map(str, SSS_TAPS))}")
    kernel = data.get("sss_kernel", defaults.sss_kernel)
    if kernel not in SSS_KERNELS:
        raise DermisError(f"{where}: render.sss_kernel must be one of {', '.join(SSS_KERNELS)}")
    penumbra = data.get("penumbra", defaults.penumbra)
    if not isinstance(penumbra, bool):
        raise DermisError(f"{where}: render.penumbra must be true or false")
    translucency = data.get("translucency", defaults.translucency)
    if not isinstance(translucency, bool):
        raise DermisError(f"{where}: render.translucency must be true or false")
    from dermis.shaders.codes import PROBE_MODES

    probe = data.get("probe", defaults.probe)
    if probe not in PROBE_MODES:
        raise DermisError(f"{where}: render.probe must be one of {', '.join(PROBE_MODES)}")
    shadow_size = data.get("shadow_map_size", defaults.shadow_map_size)
    if isinstance(shadow_size, bool) or not isinstance(shadow_size, int) or not 16 <= shadow_size <= 8192:
        raise DermisError(f"{where}: render.shadow_map_size must be an integer in 16..8192")
    return RenderSettings(
        exposure=real(data.get("exposure", defaults.exposure), f"{where} render.exposure", EXPOSURE_EV),
        background=_vector(data.get("background", defaults.background), f"{where} render.background", bounds=LIGHT),
        curvature=curvature,
        sss_taps=taps,
        sss_kernel=kernel,
        sss_width=_number(data.get("sss_width", defaults.sss_width), f"{where} render.sss_width", 0.0, maximum=100.0),
        follow_surface=_number(
            data.get("follow_surface", defaults.follow_surface), f"{where} render.follow_surface", 0.0, maximum=1e3
        ),
        translucency_scale=_number(
            data.get("translucency_scale", defaults.translucency_scale),
            f"{where} render.translucency_scale",
            0.0,
            maximum=100.0,
        ),
        shadow_map_size=shadow_size,
        penumbra=penumbra,
        translucency=translucency,
        probe=probe,
    )


def _probe(data: dict, where: str, folder: Path | None) -> Probe:
    _check_keys(data, {"position", "environment", "sh", "intensity", "rotation", "window"}, f"{where} [probe]")
    from dermis.sh.windowing import WINDOWS

    window = data.get("window", "none")
    if window not in WINDOWS:
        raise DermisError(f"{where}: probe.window must be one of {', '.join(WINDOWS)}")
    environment = data.get("environment")
    if environment is None and ("intensity" in data or "rotation" in data):
        raise DermisError(f"{where}: probe.intensity and probe.rotation apply to an environment; the probe has none")
    if environment is not None:
        if not isinstance(environment, str):
            raise DermisError(f"{where}: probe.environment must be a file path or a shipped environment's name")
        environment = Path(environment)
        if str(environment) in BUILTIN_ENVIRONMENTS:
            environment = builtin_environment(str(environment))
        elif folder is not None and not environment.is_absolute():
            environment = folder / environment
        if not environment.is_file():
            raise DermisError(f"{where}: probe environment map not found: {environment}")
    sh = data.get("sh")
    if sh is not None:
        array = reals(sh, f"{where} probe.sh (9 rows of 3 numbers)", RADIANCE, shape=(9, 3))
        sh = tuple(tuple(float(v) for v in row) for row in array)
    return Probe(
        _vector(data.get("position", (0.0, 0.0, 0.0)), f"{where} probe.position"),
        environment,
        sh,
        _number(data.get("intensity", 1.0), f"{where} probe.intensity", 0.0, maximum=LIGHT.high),
        _number(data.get("rotation", 0.0), f"{where} probe.rotation", -360.0, maximum=360.0),
        window,
    )


def scene_from_dict(data: dict, name: str = "scene", folder: Path | None = None) -> Scene:
    """Build a :class:`Scene` from the parsed TOML tables (see the module docstring)."""
    from dermis.shaders.material import material_values

    if not isinstance(data, dict):
        raise DermisError(f"{name}: a scene must be a table")
    _check_keys(data, {"camera", "lights", "objects", "material", "probe", "render"}, name)
    lights = data.get("lights", [])
    objects = data.get("objects", [])
    if not isinstance(lights, list) or not isinstance(objects, list) or not objects:
        raise DermisError(f"{name}: a scene needs [[objects]] (at least one) and [[lights]] as arrays of tables")
    probe = data.get("probe")
    if probe is not None:
        probe = _probe(probe, name, folder)
    settings = _settings(data.get("render", {}), name)
    if settings.probe != "none" and probe is None:
        raise DermisError(f"{name}: render.probe = {settings.probe!r} needs a [probe] table")
    return Scene(
        name=name,
        camera=_camera(data.get("camera", {}), name),
        lights=tuple(_light(item, name) for item in lights),
        objects=tuple(_object(item, name) for item in objects),
        material=material_values(data.get("material", {})),
        probe=probe,
        settings=settings,
        folder=folder,
    )


def _framing_scene(path: Path) -> Scene:
    """A scene around a bare mesh file: camera on +z fitted to its bounds, one key light."""
    from dermis.render.meshes import load_mesh_file

    return framing_scene(load_mesh_file(path), path.stem, str(path.resolve()), path.parent)


def framing_scene(meshes, name: str, mesh: str, folder: Path | None = None) -> Scene:
    """A scene around ``meshes`` (one object, loaded already): camera on +z fitted to their
    bounds, one shadow-casting key light, the default skin material and settings.

    Parameters
    ----------
    meshes : list of dermis.render.meshes.Mesh
    name : str
        The scene's name.
    mesh : str
        The object's ``mesh`` (the file it came from).
    folder : Path, optional
        Where relative paths of the scene resolve.
    """
    from dermis.shaders.material import material_values

    low = np.min([m.bounds[0] for m in meshes], axis=0)
    high = np.max([m.bounds[1] for m in meshes], axis=0)
    # Python floats, as a TOML scene's are (the viewer writes the camera and light as JSON).
    centre = 0.5 * (low.astype(np.float64) + high)
    radius = 0.5 * float(np.linalg.norm(high - low))
    if not radius > 0.0:  # a zero-size camera range would divide by zero in the projection
        raise DermisError(f"mesh {mesh} has all its vertices at one point; there is nothing to frame")
    fov = 20.0
    distance = radius / math.sin(math.radians(fov / 2)) * 1.05
    camera = Camera(
        tuple(float(v) for v in centre + [0.0, 0.0, distance]),
        tuple(float(v) for v in centre),
        (0.0, 1.0, 0.0),
        fov,
        distance * 0.05,
        distance * 4,
    )
    key = Light(
        "directional",
        tuple(float(v) for v in np.array([-0.5, -0.3, -1.0]) / np.linalg.norm([-0.5, -0.3, -1.0])),
        color=(1.0, 0.96, 0.9),
        intensity=1.0,
        shadows=True,
    )
    item = SceneObject(mesh, (0.0, 0.0, 0.0), (0.8, 0.52, 0.42), "skin", {})
    return Scene(name, camera, (key,), (item,), material_values(), None, RenderSettings(), folder)


def load_scene(scene) -> Scene:
    """A scene by built-in name, TOML file, or mesh file (.gltf/.glb/.obj, framed automatically).

    Parameters
    ----------
    scene : str, Path or Scene
        One of :data:`BUILTIN_SCENES`, a ``.toml`` scene file, a mesh file, or a Scene (returned).

    Raises
    ------
    DermisError
        For an unknown name, a missing or malformed file, or invalid values.
    """
    if isinstance(scene, Scene):
        return scene
    if not isinstance(scene, (str, Path)) or not str(scene):
        raise DermisError(
            f"a scene is a built-in name ({', '.join(BUILTIN_SCENES)}), a .toml or mesh file path or a Scene, "
            f"got {describe(scene)}"
        )
    key = str(scene)
    if key in BUILTIN_SCENES:
        text = resources.files("dermis.render").joinpath("scenes", f"{key}.toml").read_text(encoding="utf-8")
        return scene_from_dict(tomllib.loads(text), key, None)
    path = Path(key)
    suffix = path.suffix.lower()
    if suffix in (".gltf", ".glb", ".obj"):
        return _framing_scene(path)
    if suffix != ".toml":
        raise DermisError(
            f"unknown scene {describe(key)}: use one of {', '.join(BUILTIN_SCENES)}, "
            "a .toml scene file or a .gltf/.glb/.obj mesh"
        )
    from dermis.io.reading import read_toml_file

    # Size, binary data and nesting depth are checked before and while parsing (dermis.io.reading).
    return scene_from_dict(read_toml_file(path, "scene file"), path.stem, path.parent)
