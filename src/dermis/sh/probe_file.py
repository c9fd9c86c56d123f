"""Probe files: band-2 radiance SH coefficients as JSON, with the basis and axes written in.

A probe file is a JSON object with ``"format": "dermis-sh-probe"``, a ``"version"``, the nine RGB
``"coefficients"`` in :mod:`dermis.sh.basis` order, and text that says what they are (basis, signs,
axes, quadrature, source). :func:`write_probe` writes one atomically (sorted keys, so the same
coefficients give the same bytes); :func:`read_probe` reads the coefficients back.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dermis.errors import DermisError
from dermis.sh.basis import as_coefficients
from dermis.validation import choice, count, describe
from dermis.validation import path as as_path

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
    "band-limited": (
        "band-limited: exact solid angles corrected by O(1/H^2) so that band-limited light projects exactly"
    ),
}

AXES_DESCRIPTION = (
    "+Y up. Equirect: row 0 at the top is +Y, theta = pi (row + 0.5) / H from +Y, "
    "phi = 2 pi (col + 0.5) / W, direction (-sin(theta) sin(phi), cos(theta), sin(theta) cos(phi)): "
    "the image centre looks down -Z and +X is to its right. Cubemap (.npy, (6, N, N, 3)): OpenGL "
    "faces +X, -X, +Y, -Y, +Z, -Z and orientation, row 0 at t = 0"
)


def probe_document(sh, source: str, shape, quadrature: str = "solid-angle") -> dict:
    """The JSON object of a probe file for coefficients ``sh`` (9, 3) projected from ``source``."""
    return {
        "format": PROBE_FILE_FORMAT,
        "version": PROBE_FILE_VERSION,
        "source": source,
        "source_shape": list(shape),
        "quantity": "radiance SH coefficients, linear RGB, in the units of the source texels",
        "basis": BASIS_DESCRIPTION,
        "basis_functions": dict(zip(COEFFICIENT_NAMES, BASIS_FUNCTIONS, strict=True)),
        "axes": AXES_DESCRIPTION,
        "solid_angles": "exact per texel: equirect (2 pi / W)(cos theta0 - cos theta1), cube atan2 corner formula",
        "quadrature": QUADRATURE_DESCRIPTIONS[quadrature],
        "coefficient_names": list(COEFFICIENT_NAMES),
        "coefficients": [[float(v) for v in row] for row in as_coefficients(sh)],
    }


def write_probe(path, sh, *, source: str, source_shape, quadrature: str = "solid-angle") -> Path:
    """Write a probe file (atomically); returns the path.

    Parameters
    ----------
    path : str or Path
        A ``.json`` file name.
    sh : array_like, shape (9, 3)
        Radiance coefficients.
    source : str
        What they were projected from (a file name, not a full path, keeps files reproducible).
    source_shape : sequence of int
        Shape of the environment array.
    quadrature : {"solid-angle", "band-limited"}
        The texel weights :func:`dermis.sh.sh_project` used.
    """
    from dermis.io.atomic import atomic_write_text

    path = Path(path)
    if path.suffix.lower() != ".json":
        raise DermisError(f"{path}: a probe is written as JSON; use a .json file name")
    quadrature = choice(quadrature, "quadrature", QUADRATURE_DESCRIPTIONS)
    if not isinstance(source, str):
        raise DermisError(f"source must be a str (what the probe was projected from), got {describe(source)}")
    try:
        source_shape = [count(side, "source_shape entry", 0, 2**31) for side in source_shape]
    except TypeError:
        raise DermisError(f"source_shape must be a sequence of integers, got {describe(source_shape)}") from None
    document = probe_document(sh, source, source_shape, quadrature)
    return atomic_write_text(path, json.dumps(document, indent=2, sort_keys=True) + "\n")


def read_probe(path) -> np.ndarray:
    """The radiance coefficients (9, 3), float64, of a probe file written by :func:`write_probe`."""
    from dermis.io.reading import read_json_file

    path = as_path(path, "probe file path")
    document = read_json_file(path, "probe file")
    if not isinstance(document, dict) or document.get("format") != PROBE_FILE_FORMAT:
        raise DermisError(f'{path} is not a dermis SH probe file (no "format": "{PROBE_FILE_FORMAT}")')
    if document.get("version") != PROBE_FILE_VERSION:
        raise DermisError(f"{path}: probe file version {describe(document.get('version'))} is not {PROBE_FILE_VERSION}")
    if "coefficients" not in document:
        raise DermisError(f"{path}: malformed probe file: no coefficients")
    return as_coefficients(document["coefficients"], f"{path}: coefficients")
