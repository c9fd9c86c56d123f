"""The report's plots, drawn with matplotlib's Agg backend and saved as reproducible PNGs.

Each function takes plain arrays (no baking happens here) and writes one PNG atomically; the same
inputs give byte-identical files (no timestamps or software tags in the PNG metadata).
"""

from __future__ import annotations

import io
import itertools
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from dermis.io.atomic import atomic_write_bytes  # noqa: E402
from dermis.io.srgb import srgb_encode  # noqa: E402

#: Line colours of the R, G, B channels.
CHANNEL_COLOURS = ("#c0392b", "#27ae60", "#2e6fd0")
CHANNEL_NAMES = ("red", "green", "blue")
_DPI = 100


def save_figure(figure, path) -> Path:
    """Write ``figure`` to ``path`` as a reproducible PNG and close it."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=_DPI, metadata={"Software": None})
    plt.close(figure)
    return atomic_write_bytes(path, buffer.getvalue())


def plot_profiles(path, radii: np.ndarray, curves: dict[str, np.ndarray]) -> Path:
    """r R(r) per channel for several profiles, one panel each.

    Parameters
    ----------
    radii : ndarray, shape (n,)
        Radii in mm.
    curves : dict of str to ndarray (n, 3)
        r R(r) in 1/mm for each profile name.
    """
    count = len(curves)
    figure, axes = plt.subplots(1, count, figsize=(4.2 * count, 3.4), squeeze=False)
    for axis, (name, values) in zip(axes[0], curves.items(), strict=True):
        for channel in range(3):
            axis.plot(radii, values[:, channel], color=CHANNEL_COLOURS[channel], label=CHANNEL_NAMES[channel])
        axis.set_title(name)
        axis.set_xlabel("radius r (mm)")
        axis.set_ylabel("r R(r) (1/mm)")
        axis.grid(alpha=0.3)
    axes[0][0].legend()
    figure.tight_layout()
    return save_figure(figure, path)


def plot_lut(path, lut: np.ndarray, kappa_max: float, title: str) -> Path:
    """A pre-integrated LUT as an image with labelled axes (N.L across, curvature down).

    Parameters
    ----------
    lut : ndarray, shape (H, W, 3) or (H, W, 1)
        Linear values; shown sRGB-encoded as a display would show them.
    """
    image = np.clip(lut, 0.0, 1.0)
    if image.shape[-1] == 1:
        image = np.repeat(image, 3, axis=-1)
    figure, axis = plt.subplots(figsize=(4.4, 3.8))
    axis.imshow(srgb_encode(image), extent=(-1.0, 1.0, kappa_max, 0.0), aspect="auto", interpolation="nearest")
    axis.set_xlabel("N.L")
    axis.set_ylabel("curvature (1/mm), row 0 at top")
    axis.set_title(title)
    figure.tight_layout()
    return save_figure(figure, path)


def plot_lut_slices(path, n_dot_l: np.ndarray, slices: dict[str, np.ndarray], curvatures: Sequence[float]) -> Path:
    """D(N.L) at a few curvatures for several geometries, red channel solid and blue dashed.

    Parameters
    ----------
    n_dot_l : ndarray, shape (n,)
    slices : dict of str to ndarray (len(curvatures), n, 3)
        D per geometry name.
    curvatures : sequence of float
        Curvature of each slice, 1/mm.
    """
    figure, axes = plt.subplots(1, len(curvatures), figsize=(4.0 * len(curvatures), 3.4), squeeze=False)
    styles = ("-", "--", ":", "-.")
    for index, (axis, kappa) in enumerate(zip(axes[0], curvatures, strict=True)):
        axis.plot(n_dot_l, np.clip(n_dot_l, 0, 1), color="#777", lw=1, label="Lambert")
        for style, (name, values) in zip(itertools.cycle(styles), slices.items()):
            for channel in (0, 2):
                axis.plot(
                    n_dot_l,
                    values[index, :, channel],
                    style,
                    color=CHANNEL_COLOURS[channel],
                    label=f"{name} ({CHANNEL_NAMES[channel]})",
                )
        axis.set_title(f"curvature {kappa:g} /mm (r = {1 / kappa:g} mm)")
        axis.set_xlabel("N.L")
        axis.set_ylabel("D (linear)")
        axis.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    figure.tight_layout()
    return save_figure(figure, path)


def plot_kernels(path, kernels: dict[str, np.ndarray]) -> Path:
    """Separable SSS kernels: weight against offset per channel, one panel per kernel.

    Parameters
    ----------
    kernels : dict of str to ndarray (samples, 4)
        (r, g, b weight, offset) with the centre tap first, as ``bake_kernel`` returns.
    """
    figure, axes = plt.subplots(1, len(kernels), figsize=(4.0 * len(kernels), 3.2), squeeze=False)
    for axis, (name, kernel) in zip(axes[0], kernels.items(), strict=True):
        order = np.argsort(kernel[:, 3], kind="stable")
        for channel in range(3):
            axis.plot(kernel[order, 3], kernel[order, channel], "o-", ms=3, color=CHANNEL_COLOURS[channel])
        axis.set_title(name)
        axis.set_xlabel("offset (kernel units)")
        axis.set_ylabel("weight")
        axis.set_yscale("log")
        axis.grid(alpha=0.3)
    figure.tight_layout()
    return save_figure(figure, path)


def plot_zh_bands(path, curvature: np.ndarray, bands: dict[str, np.ndarray], lambert: Sequence[float]) -> Path:
    """Zonal-harmonics coefficients z_l against curvature, one panel per band.

    Parameters
    ----------
    curvature : ndarray, shape (n,)
        1/mm.
    bands : dict of str to ndarray (3, n, 3)
        [l, i, c] ZH coefficient per method name.
    lambert : sequence of 3 float
        The clamped cosine's z_l, drawn as a reference line.
    """
    figure, axes = plt.subplots(1, 3, figsize=(13.0, 3.4))
    styles = ("-", "--", ":", "-.")
    for band, axis in enumerate(axes):
        axis.axhline(lambert[band], color="#777", lw=1, label="Lambert")
        for style, (name, values) in zip(itertools.cycle(styles), bands.items()):
            for channel in range(3):
                axis.plot(
                    curvature,
                    values[band, :, channel],
                    style,
                    color=CHANNEL_COLOURS[channel],
                    label=f"{name}" if channel == 0 else None,
                )
        axis.set_title(f"band l = {band}")
        axis.set_xlabel("curvature (1/mm)")
        axis.set_ylabel("z_l")
        axis.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    figure.tight_layout()
    return save_figure(figure, path)


def plot_error_against_radius(path, radii: Sequence[float], errors: dict[str, Sequence[float]], metric: str) -> Path:
    """One line per model: an error metric against sphere radius (log x axis).

    Parameters
    ----------
    radii : sequence of float
        Sphere radii in mm.
    errors : dict of str to sequence of float
        The metric per model, one value per radius.
    """
    figure, axis = plt.subplots(figsize=(6.4, 4.0))
    for name, values in errors.items():
        axis.plot(radii, values, "o-", ms=4, label=name)
    axis.set_xscale("log")
    axis.set_xticks(list(radii), [f"{radius:g}" for radius in radii])
    axis.minorticks_off()
    axis.set_xlabel("sphere radius (mm)")
    axis.set_ylabel(metric)
    axis.grid(alpha=0.3, which="both")
    axis.legend(fontsize=8)
    figure.tight_layout()
    return save_figure(figure, path)
