"""Plots of diffusion profiles: r R(r) per channel, the form in which profiles are usually compared.

r R(r) (1/mm) is proportional to the light that exits at distance r, so a profile's area under the
curve is its total reflectance / 2 pi and narrow lobes are not hidden by the 1/r core some
profiles have. The PNG is rendered by matplotlib's Agg backend without a software tag or a
timestamp, so equal inputs give equal bytes (with the same matplotlib and FreeType).
"""

from __future__ import annotations

import io

import numpy as np

from dermis.profiles.base import Profile, as_profile
from dermis.validation import Range, real

#: Right end of the distance axis, mm.
PLOT_RANGE_MM = Range(1e-3, 1e4, "mm")

#: Line colours, one per channel (matplotlib's tab10 red, green and blue).
PLOT_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")

#: Fraction of the light that the default distance range holds in the widest channel.
PLOT_CDF = 0.99


def plot_profile(item: Profile, fitted: Profile | None = None, r_max: float | None = None) -> bytes:
    """PNG bytes of r R(r) per channel, the fit dashed; identical bytes for identical inputs.

    Parameters
    ----------
    item : Profile
        The profile to draw.
    fitted : Profile, optional
        A fit drawn dashed in the same colours.
    r_max : float, optional
        Right end of the distance axis in mm, in [1e-3, 1e4]; default: the radius holding 99% of the light in the
        widest channel.

    Returns
    -------
    bytes
        The PNG file (700 x 450 pixels, RGBA).
    """
    # The Agg canvas is used directly, so the global pyplot backend is left alone.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    item = as_profile(item)
    if fitted is not None:
        fitted = as_profile(fitted, "fitted")
    if r_max is None:
        r_max = min(float(np.max(item.inverse_cdf(PLOT_CDF))), PLOT_RANGE_MM.high)
    r_max = real(r_max, "the plot range r_max", PLOT_RANGE_MM)
    radius = np.linspace(0.0, r_max, 801)
    figure = Figure(figsize=(7.0, 4.5), dpi=100)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    density = radius[:, None] * item.reflectance(radius)
    for channel, colour in enumerate(PLOT_COLOURS):
        axes.plot(
            radius,
            density[:, channel],
            color=colour,
            linewidth=1.8 if fitted is None else 3.0,
            alpha=1.0 if fitted is None else 0.4,
            label=f"{'RGB'[channel]} profile",
        )
    if fitted is not None:
        approx = radius[:, None] * fitted.reflectance(radius)
        count = fitted.gaussians[0].size if fitted.gaussians is not None else 0
        for channel, colour in enumerate(PLOT_COLOURS):
            axes.plot(
                radius,
                approx[:, channel],
                color=colour,
                linewidth=1.3,
                linestyle="--",
                label=f"{'RGB'[channel]} fit, {count} Gaussians",
            )
    axes.set_xlim(0.0, r_max)
    axes.set_ylim(bottom=0.0)
    axes.set_xlabel("distance from the point of entry r (mm)")
    axes.set_ylabel("r R(r) (1/mm)")
    axes.set_title(f"{item.name or item.kind}: radial profile per channel")
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize="small")
    figure.tight_layout()
    buffer = io.BytesIO()
    # No software tag or timestamp, so the bytes depend on the inputs only.
    figure.savefig(buffer, format="png", metadata={"Software": None})
    return buffer.getvalue()
