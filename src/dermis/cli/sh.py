"""``dermis sh``: spherical-harmonics light probes from environment maps.

``dermis sh project ENVMAP -o probe.json`` projects an equirect (.exr, .hdr or .npy; a .npy may
also hold a (6, N, N, 3) cubemap) onto band-2 real SH, prints the nine RGB coefficients and writes
them as JSON with the basis, sign convention and axes written into the file. ``--quadrature
band-limited`` uses texel weights that project band-limited light exactly
(:func:`dermis.sh.sh_project`).
"""

from __future__ import annotations

from pathlib import Path

import click

from dermis.cli.process import one_line
from dermis.errors import DermisError


@click.group(name="sh")
def command() -> None:
    """Spherical-harmonics light probes (band 2, +Y up, linear radiance)."""


@command.command("project")
@click.argument("envmap", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="JSON file for the coefficients (with the basis and axes written into it).",
)
@click.option(
    "--quadrature",
    type=click.Choice(("solid-angle", "band-limited")),
    default="solid-angle",
    show_default=True,
    help="Texel weights: exact solid angles, or weights exact for band-limited light.",
)
def project(envmap: Path, output: Path | None, quadrature: str) -> None:
    """Project ENVMAP (.exr, .hdr, .npy equirect or .npy cubemap) onto 9 RGB SH coefficients."""
    import numpy as np
    from rich.console import Console
    from rich.table import Table

    from dermis.sh import read_environment, sh_project
    from dermis.sh.probe_file import BASIS_FUNCTIONS, COEFFICIENT_NAMES, write_probe

    if output is not None:
        if output.suffix.lower() != ".json":
            raise DermisError(f"-o {output}: the probe is written as JSON; use a .json file name")
        folder = output.parent if str(output.parent) else Path(".")
        if not folder.is_dir():
            raise DermisError(f"cannot write {output}: folder {folder} does not exist")
    env = read_environment(envmap)
    sh = sh_project(env, quadrature=quadrature)
    if output is not None:  # the work first: a reader that stops early loses only text
        write_probe(output, sh, source=envmap.name, source_shape=np.shape(env), quadrature=quadrature)
    table = Table(title=f"radiance SH of {one_line(envmap.name)} (linear RGB)")
    for label in ("coefficient", "basis function", "R", "G", "B"):
        table.add_column(label, justify="right" if label in "RGB" else "left")
    for name, basis, row in zip(COEFFICIENT_NAMES, BASIS_FUNCTIONS, sh, strict=True):
        table.add_row(name, basis, *(f"{v:.6g}" for v in row))
    Console(highlight=False, soft_wrap=True, markup=False).print(table)
    if output is not None:
        click.echo(f"wrote {one_line(output)}")
