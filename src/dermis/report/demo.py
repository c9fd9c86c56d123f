"""``dermis demo``: bake the skin kit, render the comparisons, measure every model, write a report.

The run is a fixed list of steps; each adds a section to one HTML page (``report.html``) and writes
its pictures next to it (``images/``), with the kit in ``kit/``. Nothing is read from outside the
package: every input is an embedded default.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dermis import __version__
from dermis.errors import DermisError
from dermis.io.atomic import atomic_write_text
from dermis.profiles import profile as resolve_profile
from dermis.report import figures
from dermis.report.html import Document, Section
from dermis.report.settings import DemoSettings

#: Profiles shown side by side in the profiles section (registered names).
SHOWN_PROFILES = ("dEon2007", "burley-hdrp", "jensen-skin1")

#: Curvatures of the LUT slices, 1/mm.
SLICE_CURVATURES = (0.5, 0.2, 0.05)

#: The light angle whose errors are drawn against radius, degrees.
PLOTTED_LIGHT_ANGLE_DEG = 90.0


@dataclass
class DemoRun:
    """State shared by the steps of one run."""

    out_dir: Path
    settings: DemoSettings
    document: Document
    summary: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    error_rows: list[dict] = field(default_factory=list)

    @property
    def images(self) -> Path:
        return self.out_dir / "images"

    def image(self, name: str) -> tuple[Path, str]:
        """(absolute path to write, path relative to the report) of an image file."""
        return self.images / name, f"images/{name}"


Progress = Callable[[str, float, float], None]


def _no_progress(step: str, done: float, total: float) -> None:
    """Progress sink used when the caller passes none."""


def _step_kit(run: DemoRun, progress: Progress) -> None:
    from dermis.bake.kit import bake_kit

    kit_dir = run.out_dir / "kit"
    paths = bake_kit(
        run.settings.profile, kit_dir, progress=lambda name, done, total: progress(f"kit: {name}", done, total)
    )
    section = run.document.section("Skin kit")
    section.paragraph(
        f"Everything an engine needs for the {run.settings.profile} profile, in kit/ next to this page; "
        "kit/README.txt says how to sample each file. Every texture has a .json sidecar with its axes, "
        "units and colour encoding."
    )
    groups: dict[str, list[Path]] = {}
    written = set(paths)
    for path in sorted(paths):
        if path.name.endswith(".json") and path.with_suffix("") in written:
            continue  # a sidecar: counted with its texture
        groups.setdefault(path.name.split(".")[0], []).append(path)
    rows = [
        [
            stem,
            ", ".join(p.name.split(".", 1)[1] if "." in p.name else p.name for p in files),
            sum(p.stat().st_size for p in files),
        ]
        for stem, files in groups.items()
    ]
    section.table(["item", "files (each texture also has a .json sidecar)", "bytes"], rows)
    run.summary.append(f"kit: {len(paths)} files in {kit_dir}")


def _step_profiles(run: DemoRun, progress: Progress) -> None:
    from dermis.profiles.fit import fit_gaussians

    radii = np.linspace(0.0, 8.0, 400)[1:]
    curves, rows = {}, []
    for index, name in enumerate(SHOWN_PROFILES):
        progress("profiles", index, len(SHOWN_PROFILES))
        shown = resolve_profile(name)
        curves[name] = radii[:, None] * shown.reflectance(radii)
        _, report = fit_gaussians(shown, 4)
        rows.append(
            [name, shown.kind, *np.round(shown.total_reflectance(), 4).tolist(), float(np.max(report.relative_l1))]
        )
    path, relative = run.image("profiles.png")
    figures.plot_profiles(path, radii, curves)
    section = run.document.section("Diffusion profiles")
    section.paragraph(
        "r R(r) per channel: the density of light leaving the skin at distance r (mm) from where it entered."
    )
    section.figure(
        relative,
        "r R(r) per channel for d'Eon's six Gaussians, Burley's normalised diffusion (HDRP skin) and Jensen's dipole (skin1).",
    )
    section.table(
        ["profile", "family", "A red", "A green", "A blue", "4-Gaussian fit error"],
        rows,
        caption="Total diffuse reflectance A per channel, and how well four Gaussians fit each profile: the "
        "fraction of the light the fit puts at the wrong distance (L1 error of r R(r)), worst channel.",
    )


def _step_luts(run: DemoRun, progress: Progress) -> None:
    from dermis.bake.preintegrated import bake_preintegrated, evaluate_preintegrated

    settings = run.settings
    section = run.document.section("Pre-integrated skin")
    section.paragraph(
        "Penner's LUT D(N.L, curvature) per channel. Ring: the exact answer for a cylinder. Sphere: the exact "
        "answer for a sphere. Penner book: the printed appendix (half circle, variances x1.414), kept for "
        "comparison. UE4: the grey LUT that UE4 multiplies by a subsurface colour."
    )
    rows = []
    geometries = ("ring", "sphere", "penner-book", "ue4")
    for index, geometry in enumerate(geometries):
        progress("pre-integrated LUTs", index, len(geometries))
        start = time.perf_counter()
        lut = bake_preintegrated(
            settings.profile, settings.lut_size, settings.lut_size, geometry=geometry, kappa_max=settings.kappa_max
        )
        elapsed = (time.perf_counter() - start) * 1e3
        rows.append([geometry, f"{lut.shape[1]}x{lut.shape[0]}", elapsed])
        path, relative = run.image(f"lut_{geometry}.png")
        figures.plot_lut(path, lut, settings.kappa_max, f"{geometry} LUT")
        section.figure(
            relative,
            f"{geometry} LUT, u = N.L * 0.5 + 0.5 across, v = curvature / {settings.kappa_max:g} down.",
            width=360,
        )
    n_dot_l = np.linspace(-1.0, 1.0, 201)
    grid_mu, grid_kappa = np.meshgrid(n_dot_l, np.array(SLICE_CURVATURES))
    slices = {
        geometry: evaluate_preintegrated(settings.profile, grid_mu, grid_kappa, geometry=geometry)
        for geometry in ("ring", "sphere")
    }
    path, relative = run.image("lut_slices.png")
    figures.plot_lut_slices(path, n_dot_l, slices, SLICE_CURVATURES)
    section.figure(
        relative, "Slices of the exact LUTs against Lambert (grey): ring solid, sphere dashed; red and blue channels."
    )
    section.table(
        ["geometry", "size", "bake time (ms)"],
        rows,
        caption="Bake times in this run (first call includes any warm-up).",
    )


def _step_kernels(run: DemoRun, progress: Progress) -> None:
    from dermis.bake.kernel import bake_kernel

    progress("separable kernels", 0, 1)
    kernels = {f"{taps} taps": bake_kernel(taps) for taps in (11, 17, 25)}
    path, relative = run.image("kernels.png")
    figures.plot_kernels(path, kernels)
    section = run.document.section("Separable SSS kernels")
    section.paragraph(
        "Jimenez et al. (2015) separable kernels with the skin defaults, strength (0.48, 0.41, 0.28) "
        "and falloff (1.0, 0.37, 0.3); the centre tap is first in the files."
    )
    section.figure(relative, "Kernel weights per channel against offset (log scale).")


def _step_zh(run: DemoRun, progress: Progress) -> None:
    from dermis.bake.zh import bake_zh

    settings = run.settings
    bands, rows = {}, []
    methods = ("sphere", "ring", "seed-mc")
    for index, method in enumerate(methods):
        progress("skin ZH", index, len(methods))
        start = time.perf_counter()
        bands[method] = bake_zh(settings.profile, settings.zh_width, kappa_max=settings.kappa_max, method=method)
        rows.append([method, (time.perf_counter() - start) * 1e3])
    curvature = settings.kappa_max * (np.arange(settings.zh_width) + 0.5) / settings.zh_width
    lambert = (0.886227, 1.023327, 0.495416)
    path, relative = run.image("zh_bands.png")
    figures.plot_zh_bands(path, curvature, bands, lambert)
    for row, method in zip(rows, methods):
        difference = np.abs(bands[method].astype(np.float64) - bands["ring"])
        row.append(float(difference.max()))
    section = run.document.section("Skin under light probes")
    section.paragraph(
        "The skin's diffuse transfer in zonal harmonics per curvature (Ready At Dawn 2013), convolved with an SH "
        "probe instead of Lambert's clamped cosine. sphere: exact band factors of the kernel on a sphere; ring: "
        "projection of the ring LUT over the whole sphere; seed-mc: the 2017 blog's Monte Carlo over the upper "
        "hemisphere only (30000 samples), biased because skin transfer does not stop at 90 degrees."
    )
    section.figure(
        relative, "z_l against curvature per band and channel (red, green, blue) for each method; grey: Lambert."
    )
    section.table(["method", "bake time (ms)", "max |z - z_ring|"], rows)


def _step_renders(run: DemoRun, progress: Progress) -> None:
    from dermis.render import render_scene, write_sheet
    from dermis.render.compare import assemble_sheet

    settings = run.settings
    sphere_frames = [(mode, dict(scene="sphere", mode=mode)) for mode in settings.compare_modes]
    sheets = (
        ("sphere", sphere_frames, "Sphere under a directional light: " + ", ".join(settings.compare_modes) + "."),
        (
            "ear",
            [
                ("translucency off", dict(scene="ear", mode="preintegrated", translucency=False)),
                ("translucency on", dict(scene="ear", mode="preintegrated", translucency=True)),
            ],
            "Ear-like slab lit from behind, Penner's LUT, without and with Jimenez's transmittance through the thickness "
            "read from the shadow map.",
        ),
        (
            "probe-sphere",
            [
                ("probe: Lambert SH", dict(scene="probe-sphere", mode="lambert", probe="lambert")),
                ("probe: skin ZH", dict(scene="probe-sphere", mode="lambert", probe="skin-zh")),
            ],
            "An emissive sphere and one SH probe, no direct light (the 2017 blog's scene): the probe convolved with "
            "Lambert's clamped cosine, and with the skin's zonal-harmonics transfer at each pixel's curvature.",
        ),
    )
    section = run.document.section("Renders")
    section.paragraph(
        "Headless OpenGL frames (Mesa llvmpipe when there is no GPU), exposure, ACES-fitted tone map, sRGB."
    )
    total = sum(len(frames) for _, frames, _ in sheets)
    done = 0
    for scene, frames, caption in sheets:
        images, labels = [], []
        for label, options in frames:
            progress("renders", done, total)
            result = render_scene(size=settings.render_size, profile=settings.profile, **options)
            images.append(result.display)
            labels.append(label)
            done += 1
        path, relative = run.image(f"render_{scene}.png")
        write_sheet(assemble_sheet(images, labels), path)
        section.figure(relative, caption)


_REFERENCE_LABELS = {"diffusion": "diffusion (quadrature)", "random_walk": "random walk (volumetric Monte Carlo)"}
_LIGHT_LABELS = {"directional": "directional light", "sh": "SH probe (the light's L2 projection)"}


def _error_summary(run: DemoRun, section: Section, rows: list[dict], reference: str, light: str) -> None:
    """One table and two plots: each model's errors against radius for one reference and light."""
    from dermis.reference import MODELS

    chosen = [row for row in rows if row["reference"] == reference and row["light"] == light]
    if not chosen:
        return
    radii = list(run.settings.radii_mm)
    models = list(dict.fromkeys(row["model"] for row in chosen))
    table, rmse, de2000 = [], {}, {}
    for model in models:
        own = [row for row in chosen if row["model"] == model]
        rmse[model] = [float(np.mean([r["rmse"] for r in own if r["radius_mm"] == radius])) for radius in radii]
        de2000[model] = [
            float(np.mean([r["mean_de2000"] for r in own if r["radius_mm"] == radius])) for radius in radii
        ]
        table.append(
            [
                model,
                MODELS[model].description,
                *rmse[model],
                float(np.max([r["max_abs"] for r in own])),
                float(np.mean([r["mean_de2000"] for r in own])),
            ]
        )
    best = {min(range(len(table)), key=lambda index: table[index][-1])}
    angles = ", ".join(f"{angle:g}" for angle in run.settings.light_angles_deg)
    section.table(
        ["model", "what it is", *[f"RMSE r={radius:g} mm" for radius in radii], "max |error|", "mean dE2000"],
        table,
        highlight=best,
        caption=f"{_LIGHT_LABELS[light]}, against {_REFERENCE_LABELS[reference]}; RMSE is the mean over light "
        f"angles {angles} degrees. Highlighted: the lowest mean CIEDE2000.",
    )
    for metric, errors, tag in (("RMSE", rmse, "rmse"), ("mean CIEDE2000", de2000, "de2000")):
        path, relative = run.image(f"error_{reference}_{light}_{tag}.png")
        figures.plot_error_against_radius(path, radii, errors, f"{metric} (mean over light angles)")
        section.figure(
            relative,
            f"{metric} against sphere radius: {_LIGHT_LABELS[light]}, {_REFERENCE_LABELS[reference]}.",
            width=520,
        )
    if reference == "random_walk":
        noise = float(np.max([row["reference_noise"] for row in chosen]))
        section.paragraph(
            f"The random walk's own noise (RMS standard error over the sphere) is at most {noise:.4f}; differences "
            "below that are not significant. It is a different physical model from the diffusion profile: a medium "
            "with Chiang et al.'s coefficients for the Burley profile (for other families, the Burley profile of the same total reflectance and mean exit "
            "distance), Fresnel transmission at entry and exit, and exits binned by position (assumed diffuse). Even "
            "flat skin therefore does not reach Lambert against it; read these rows for how the models rank, not "
            "for their absolute error."
        )
    means = {model: float(np.mean(values)) for model, values in de2000.items()}
    winner = min(means, key=means.get)
    baseline = "lambert" if light == "directional" else "sh_lambert"
    compared = f", {baseline} {means[baseline]:.3f}" if baseline in means and baseline != winner else ""
    run.summary.append(
        f"{_LIGHT_LABELS[light]} vs {_REFERENCE_LABELS[reference]}: best {winner} "
        f"(mean dE2000 {means[winner]:.3f}{compared})"
    )


def _write_error_csv(path: Path, rows: list[dict]) -> Path:
    """Every row of the error table as CSV (columns: dermis.reference.ROW_KEYS), written atomically."""
    import csv
    import io

    from dermis.reference import ROW_KEYS

    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(ROW_KEYS), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow(
            {key: (repr(float(value)) if isinstance(value, float) else value) for key, value in row.items()}
        )
    return atomic_write_text(path, buffer.getvalue())


def _step_errors(run: DemoRun, progress: Progress) -> None:
    from dermis.reference import error_table

    settings = run.settings
    rows = error_table(
        settings.profile,
        radii=settings.radii_mm,
        light_angles_deg=settings.light_angles_deg,
        size=settings.reference_size,
        models=settings.error_models,
        references=("diffusion", "random_walk"),
        photons=settings.random_walk_photons,
        lut_size=settings.lut_size,
        kappa_max=settings.kappa_max,
        zh_width=settings.zh_width,
        progress=lambda done, total: progress("accuracy against ground truth", done, total),
    )
    run.error_rows = rows
    _write_error_csv(run.out_dir / "errors.csv", rows)
    section = run.document.section("Accuracy against ground truth")
    section.paragraph(
        "Each model shades spheres of several radii. The diffusion ground truth is the exact surface integral of the "
        "same profile over the sphere (quadrature); the physical one is a volumetric random walk with Chiang et al.'s "
        "(2016) coefficients and a refractive boundary. Values are normalised scattered irradiance for unit "
        "irradiance; CIEDE2000 is taken after the same exposure and tone map. Probe models (sh_*) are compared with "
        "the diffusion answer under the same SH probe."
    )
    for reference, light in (("diffusion", "directional"), ("diffusion", "sh"), ("random_walk", "directional")):
        _error_summary(run, section, rows, reference, light)
    section.table(
        ["model", "radius (mm)", "light angle (deg)", "light", "reference", "RMSE", "max |error|", "mean dE2000"],
        [
            [
                row["model"],
                row["radius_mm"],
                row["light_angle_deg"],
                row["light"],
                row["reference"],
                row["rmse"],
                row["max_abs"],
                row["mean_de2000"],
            ]
            for row in rows
        ],
        caption="Every configuration (also in errors.csv next to this page).",
    )


def _step_sphere_images(run: DemoRun, progress: Progress) -> None:
    from dermis.io.atomic import atomic_write_bytes
    from dermis.reference import light_direction, model_image, reference_image, tone_map
    from dermis.render.output import png_bytes

    settings = run.settings
    radius = 5.0
    light = light_direction(PLOTTED_LIGHT_ANGLE_DEG)
    size = settings.reference_size * 2
    progress("sphere images", 0, 1)
    panels = [("diffusion truth", reference_image(settings.profile, radius, light, size))]
    for model in ("lambert", "preintegrated_ring", "preintegrated_sphere", "ssss_17"):
        panels.append(
            (
                model,
                model_image(
                    model,
                    settings.profile,
                    radius,
                    light,
                    size,
                    lut_size=settings.lut_size,
                    kappa_max=settings.kappa_max,
                ),
            )
        )
    strip = np.concatenate([tone_map(image) for _, image in panels], axis=1)
    strip = np.clip(np.round(strip * 255.0), 0, 255).astype(np.uint8)
    path, relative = run.image("spheres_5mm.png")
    atomic_write_bytes(path, png_bytes(strip))
    section = run.document.section("Ground truth and models side by side")
    section.figure(
        relative,
        f"A {radius:g} mm sphere lit at {PLOTTED_LIGHT_ANGLE_DEG:g} degrees from the view, left to right: "
        + ", ".join(name for name, _ in panels)
        + ".",
    )


STEPS: tuple[tuple[str, Callable[[DemoRun, Progress], None]], ...] = (
    ("kit", _step_kit),
    ("profiles", _step_profiles),
    ("pre-integrated LUTs", _step_luts),
    ("separable kernels", _step_kernels),
    ("skin ZH", _step_zh),
    ("renders", _step_renders),
    ("accuracy against ground truth", _step_errors),
    ("sphere images", _step_sphere_images),
)


def _settings_section(run: DemoRun) -> Section:
    section = run.document.section("Settings")
    import numpy
    import scipy

    rows = run.settings.as_rows() + [
        ["dermis", __version__],
        ["python", platform.python_version()],
        ["numpy", numpy.__version__],
        ["scipy", scipy.__version__],
    ]
    section.table(["setting", "value"], rows)
    section.table(["step", "time (s)"], [[name, seconds] for name, seconds in run.timings.items()])
    return section


def prepare_output(out_dir, settings: DemoSettings) -> Path:
    """Check the settings' profile and create ``out_dir`` and ``out_dir/images``; returns the folder.

    Raises
    ------
    DermisError
        Unknown profile, or a folder that cannot be created.
    """
    resolve_profile(settings.profile)
    out_dir = Path(out_dir)
    try:
        (out_dir / "images").mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise DermisError(f"cannot create output folder {out_dir}: {error.strerror}") from None
    return out_dir


def run_demo(out_dir="out", settings: DemoSettings | None = None, progress: Progress | None = None) -> DemoRun:
    """Run every step and write ``out_dir/report.html``.

    Parameters
    ----------
    out_dir : str or Path
        Output folder, created if missing: ``report.html``, ``images/`` and ``kit/``.
    settings : DemoSettings, optional
        :meth:`DemoSettings.full` by default.
    progress : callable(step, done, total), optional
        Progress of the current step.

    Returns
    -------
    DemoRun
        With ``summary`` lines, per-step ``timings`` and the error table rows.
    """
    settings = settings or DemoSettings.full()
    progress = progress or _no_progress
    out_dir = prepare_output(out_dir, settings)
    document = Document(
        f"dermis {__version__}: skin shading report",
        subtitle=f"Profile {settings.profile}. Every approximation against a ground truth; distances in mm, values linear.",
    )
    run = DemoRun(out_dir, settings, document)
    for name, step in STEPS:
        start = time.perf_counter()
        step(run, progress)
        run.timings[name] = time.perf_counter() - start
        progress(name, 1, 1)
    _settings_section(run)
    atomic_write_text(out_dir / "report.html", document.render())
    run.summary.append(f"report: {out_dir / 'report.html'}")
    return run
