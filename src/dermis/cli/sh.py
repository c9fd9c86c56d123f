"""``dermis sh``: spherical-harmonics light probes from environment maps.

``dermis sh project ENVMAP -o probe.json`` projects an equirect (.exr, .hdr or .npy; a .npy may
also hold a (6, N, N, 3) cubemap) onto band-2 real SH, prints the nine RGB coefficients and writes
them as JSON with the basis, sign convention and axes written into the file. ``--quadrature
band-limited`` uses texel weights that project band-limited light exactly
(:func:`dermis.sh.sh_project`).
"""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np
from rich.console import Console
from rich.table import Table

from dermis.errors import DermisError

#: ``"format"`` and ``"version"`` of the probe files ``project`` writes.
PROBE_FILE_FORMAT = "dermis-sh-probe"
PROBE_FILE_VERSION = 1

#: Coefficient labels in storage order.
COEFFICIENT_NAMES = ("L00", "L1-1", "L10", "L11", "L2-2", "L2-1", "L20", "L21", "L22")

#: What each coefficient's basis function is, in storage order.
BASIS_FUNCTIONS = (
    "0.282095",
    "0.488603 y",
    "0.488603 z",
    "0.488603 x",
    "1.092548 x y",
    "1.092548 y z",
    "0.315392 (3 z^2 - 1)",
    "1.092548 x z",
    "0.546274 (x^2 - y^2)",
)

BASIS_DESCRIPTION = (
    "real spherical harmonics up to band 2 (Ramamoorthi & Hanrahan 2001), coefficient k = "
    "l (l + 1) + m, all signs positive (no Condon-Shortley phase); irradiance E(n) = "
    "sum_k A_l L_k Y_k(n) with A = (pi, 2 pi / 3, pi / 4)"
)

QUADRATURE_DESCRIPTIONS = {
    "solid-angle": "solid-angle: sum of texel radiance x basis at the texel centre x exact solid angle",
    "band-limited": "band-limited: exact solid angles corrected by O(1/H^2) so that band-limited light projects exactly",
}

AXES_DESCRIPTION = (
    "+Y up. Equirect: row 0 at the top is +Y, theta = pi (row + 0.5) / H from +Y, "
    "phi = 2 pi (col + 0.5) / W, direction (-sin(theta) sin(phi), cos(theta), sin(theta) cos(phi)): "
    "the image centre looks down -Z and +X is to its right. Cubemap (.npy, (6, N, N, 3)): OpenGL "
    "faces +X, -X, +Y, -Y, +Z, -Z and orientation, row 0 at t = 0"
)


def probe_document(sh: np.ndarray, source: str, shape, quadrature: str = "solid-angle") -> dict:
    """The JSON object ``dermis sh project`` writes for coefficients ``sh`` (9, 3)."""
    return {
        "format": PROBE_FILE_FORMAT,
        "version": PROBE_FILE_VERSION,
        "source": source,
        "source_shape": list(shape),
        "quantity": "radiance SH coefficients, linear RGB, in the units of the source texels",
        "basis": BASIS_DESCRIPTION,
        "basis_functions": dict(zip(COEFFICIENT_NAMES, BASIS_FUNCTIONS)),
        "axes": AXES_DESCRIPTION,
        "solid_angles": "exact per texel: equirect (2 pi / W)(cos theta0 - cos theta1), cube atan2 corner formula",
        "quadrature": QUADRATURE_DESCRIPTIONS[quadrature],
        "coefficient_names": list(COEFFICIENT_NAMES),
        "coefficients": [[float(v) for v in row] for row in sh],
    }


@click.group(name="sh")
def command() -> None:
    """Spherical-harmonics light probes (band 2, +Y up, linear radiance)."""


@command.command("project")
@click.argument("envmap", type=click.Path(dir_okay=False, path_type=Path))
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="JSON file for the coefficients (with the basis and axes written into it).")
@click.option("--quadrature", type=click.Choice(("solid-angle", "band-limited")), default="solid-angle",
              show_default=True,
              help="Texel weights: exact solid angles, or weights exact for band-limited light.")
def project(envmap: Path, output: Path | None, quadrature: str) -> None:
    """Project ENVMAP (.exr, .hdr, .npy equirect or .npy cubemap) onto 9 RGB SH coefficients."""
    from dermis.io.atomic import atomic_write_text
    from dermis.sh import read_environment, sh_project

    if output is not None:
        if output.suffix.lower() != ".json":
            raise DermisError(f"-o {output}: the probe is written as JSON; use a .json file name")
        folder = output.parent if str(output.parent) else Path(".")
        if not folder.is_dir():
            raise DermisError(f"cannot write {output}: folder {folder} does not exist")
    env = read_environment(envmap)
    sh = sh_project(env, quadrature=quadrature)
    table = Table(title=f"radiance SH of {envmap.name} (linear RGB)")
    for label in ("coefficient", "basis function", "R", "G", "B"):
        table.add_column(label, justify="right" if label in "RGB" else "left")
    for name, basis, row in zip(COEFFICIENT_NAMES, BASIS_FUNCTIONS, sh):
        table.add_row(name, basis, *(f"{v:.6g}" for v in row))
    Console(highlight=False, soft_wrap=True).print(table)
    if output is not None:
        document = probe_document(sh, envmap.name, np.shape(env), quadrature)
        atomic_write_text(output, json.dumps(document, indent=2, sort_keys=True) + "\n")
        click.echo(f"wrote {output}")
