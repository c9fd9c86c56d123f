"""``dermis render`` and ``dermis compare``: headless frames and labelled comparison sheets.

Thin: options are parsed here, everything else is :mod:`dermis.render`.
"""

from __future__ import annotations

import click

from dermis.cli.options import LazyChoice, LazyFloatRange, parse_size, parse_triple
from dermis.cli.process import is_standard_output, one_line
from dermis.errors import DermisError

# The renderer (moderngl, EGL) is imported inside the commands; option choices and ranges are read
# from it only when a render command parses its options or shows its help.


def _material(assignments) -> dict:
    overrides = {}
    for item in assignments:
        name, sep, value = item.partition("=")
        if not sep:
            raise DermisError(f"--set takes NAME=VALUE (VALUE a number or r,g,b), got {item!r}")
        try:
            numbers = [float(v) for v in value.split(",")]
        except ValueError:
            raise DermisError(f"--set {name}: {value!r} is not a number or r,g,b") from None
        overrides[name.strip()] = numbers[0] if len(numbers) == 1 else numbers
    return overrides


def _scene(
    scene,
    exposure,
    curvature,
    sss_taps,
    sss_kernel,
    sss_width,
    camera_position,
    camera_target,
    fov,
    light_scale,
    material,
):
    from dermis.render.scene import load_scene

    loaded = load_scene(scene)
    settings = {
        key: value
        for key, value in (
            ("exposure", exposure),
            ("curvature", curvature),
            ("sss_taps", sss_taps),
            ("sss_kernel", sss_kernel),
            ("sss_width", sss_width),
        )
        if value is not None
    }
    if settings:
        loaded = loaded.with_settings(**settings)
    loaded = loaded.with_camera(
        position=None if camera_position is None else parse_triple(camera_position, "--camera-position"),
        target=None if camera_target is None else parse_triple(camera_target, "--camera-target"),
        fov_y=fov,
    )
    if light_scale is not None:
        loaded = loaded.with_light_scale(light_scale)
    if material:
        loaded = loaded.with_material(**_material(material))
    return loaded


def _scene_options(function):
    """Options shared by render and compare."""
    options = [
        click.option(
            "--translucency",
            type=click.Choice(["on", "off"]),
            default=None,
            help="Light transmitted through thin parts (shadow-casting lights) [default: the scene's "
            "render.translucency; on in head-backlit, off elsewhere].",
        ),
        click.option(
            "--penumbra",
            type=click.Choice(["on", "off"]),
            default=None,
            help="Penner's penumbra: shadow edges on skin scattered by the profile, in the pre-integrated "
            "modes [default: the scene's render.penumbra, on].",
        ),
        click.option(
            "--probe",
            type=LazyChoice("dermis.render.pipeline:PROBE_MODES"),
            default=None,
            help="Diffuse from the scene's SH probe: Lambert or skin zonal harmonics [default: the scene's "
            "render.probe; skin-zh in head and head-backlit, none elsewhere].",
        ),
        click.option("--size", default=None, help="N or WIDTHxHEIGHT, pixels [render: 512, compare: 256 per frame]."),
        click.option(
            "--profile",
            "profile_name",
            default="dEon2007",
            show_default=True,
            help="Diffusion profile: registered name or profile .json file.",
        ),
        click.option(
            "--lut-geometry",
            type=LazyChoice("dermis.render.pipeline:LUT_GEOMETRIES"),
            default="ring",
            show_default=True,
            help="Geometry of the pre-integrated LUT.",
        ),
        click.option(
            "--exposure",
            type=LazyFloatRange("dermis.validation:EXPOSURE_EV"),
            default=None,
            help="Exposure in EV (overrides the scene).",
        ),
        click.option(
            "--curvature",
            type=LazyChoice("dermis.render.scene:CURVATURE_SOURCES"),
            default=None,
            help="Curvature from smoothed mesh vertices or screen-space derivatives.",
        ),
        click.option(
            "--sss-taps",
            type=LazyChoice("dermis.render.scene:SSS_TAPS", convert=str),
            default=None,
            help="Separable SSS taps.",
        ),
        click.option(
            "--sss-kernel",
            type=LazyChoice("dermis.render.scene:SSS_KERNELS"),
            default=None,
            help="SSS kernel: the profile's own, or SeparableSSS.h's reference kernel.",
        ),
        click.option("--sss-width", type=float, default=None, help="Scale of the SSS kernel (1 = the profile's mm)."),
        click.option("--camera-position", default=None, help="x,y,z in mm."),
        click.option("--camera-target", default=None, help="x,y,z in mm."),
        click.option(
            "--fov",
            type=LazyFloatRange("dermis.validation:FOV_DEG"),
            default=None,
            help="Vertical field of view, degrees.",
        ),
        click.option(
            "--light-scale",
            type=LazyFloatRange("dermis.validation:LIGHT"),
            default=None,
            help="Multiply every light's intensity.",
        ),
        click.option(
            "--set",
            "material",
            multiple=True,
            metavar="NAME=VALUE",
            help=(
                "Skin material parameter (roughness, specular, subsurface_color, normal_blur, bump_amplitude, "
                "bump_frequency)."
            ),
        ),
    ]
    for option in reversed(options):
        function = option(function)
    return function


def _prepare(scene, options, default_size: str):
    from dermis.render.pipeline import CONSTANT_MAX_SIZE

    loaded = _scene(
        scene,
        options["exposure"],
        options["curvature"],
        int(options["sss_taps"]) if options["sss_taps"] else None,
        options["sss_kernel"],
        options["sss_width"],
        options["camera_position"],
        options["camera_target"],
        options["fov"],
        options["light_scale"],
        options["material"],
    )
    if options["penumbra"] is not None:
        loaded = loaded.with_settings(penumbra=options["penumbra"] == "on")
    return loaded, {
        "translucency": None if options["translucency"] is None else options["translucency"] == "on",
        "probe": options["probe"],
        "size": parse_size(options["size"] or default_size, unit="pixels", maximum=CONSTANT_MAX_SIZE),
        "profile": options["profile_name"],
        "lut_geometry": options["lut_geometry"],
    }


@click.command("render")
@click.argument("scene")
@click.option(
    "--mode",
    type=LazyChoice("dermis.render.pipeline:MODES"),
    default="preintegrated",
    show_default=True,
    help="Diffuse shading model.",
)
@_scene_options
@click.option(
    "-o",
    "--output",
    required=True,
    type=click.Path(dir_okay=False),
    help=".exr (linear radiance before tone mapping) or .png (tone-mapped sRGB, 8-bit).",
)
def command(scene, mode, output, **options):
    """Render SCENE headless: a built-in scene (sphere, ear, probe-sphere, face), a .toml scene
    file or a .gltf/.glb/.obj mesh. Units: mm."""
    from pathlib import Path

    from dermis.io.atomic import is_stream
    from dermis.profiles import profile as resolve_profile
    from dermis.render.context import renderer_name
    from dermis.render.output import FRAME_SUFFIXES, write_frame
    from dermis.render.pipeline import render_scene

    if Path(output).suffix.lower() not in FRAME_SUFFIXES and not is_stream(output):
        raise DermisError(f"-o must end in {' or '.join(FRAME_SUFFIXES)} (or be a pipe or terminal: PNG), got {output}")
    loaded, keywords = _prepare(scene, options, "512")
    result = render_scene(loaded, mode=mode, **keywords)
    description = f"dermis render {loaded.name} --mode {mode} (linear scene radiance before exposure and tone map)"
    path = write_frame(
        result, output, metadata={"texture": description, "profile": resolve_profile(keywords["profile"])}
    )
    height, width, _ = result.linear.shape
    milliseconds = result.timings["total_cpu_ms"]
    click.echo(
        f"wrote {one_line(path)} ({width}x{height}, {mode}, {milliseconds:.0f} ms on {renderer_name()})",
        err=is_standard_output(path),
    )


@click.command("compare")
@click.argument("scene")
@click.option(
    "--modes",
    default=None,
    help="Comma-separated modes, in sheet order.  [default: every mode of --mode, in its order]",
)
@_scene_options
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False), help="Sheet .png.")
def compare_command(scene, modes, output, **options):
    """Render SCENE in several modes side by side, labelled, as one PNG sheet."""
    from pathlib import Path

    from dermis.io.atomic import is_stream
    from dermis.render.compare import compare, parse_modes, write_sheet
    from dermis.render.pipeline import MODES

    if Path(output).suffix.lower() != ".png" and not is_stream(output):
        raise DermisError(f"-o must be a .png file (or a pipe or terminal), got {output}")
    modes = parse_modes(MODES if modes is None else modes)
    loaded, keywords = _prepare(scene, options, "256")
    sheet = compare(loaded, modes, **keywords)
    path = write_sheet(sheet, output)
    click.echo(f"wrote {one_line(path)} ({', '.join(modes)})", err=is_standard_output(path))


commands = (command, compare_command)
