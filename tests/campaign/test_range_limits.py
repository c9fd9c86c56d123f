"""The ends of dermis.validation's ranges are accepted, and the bakers are right there.

At the narrow end (length scales of 1 um) every profile's pre-integrated LUT is Lambert's
saturate(N.L); at the wide end (a Gaussian of variance 1e4 mm^2 on a sphere of 10 um, the largest
curvature accepted) light spreads over the whole sphere or ring, so the LUT is the mean of
saturate(cos) over it (1/4 on a sphere, 1/pi on a ring) and the ZH transfer keeps band 0 only.
Just outside the ranges the same calls are refused.
"""

from __future__ import annotations

import numpy as np
import pytest

from dermis import DermisError
from dermis.bake import bake_preintegrated, bake_zh
from dermis.profiles import Burley, Dipole, GaussianSum
from dermis.sh.irradiance import DATA_LAMBERT_ZH
from dermis.validation import (
    CURVATURE_MAX_PER_MM,
    DIPOLE_COEFFICIENT_PER_MM,
    GAUSSIAN_VARIANCE_MM2,
    LENGTH_SCALE_MM,
)

NARROWEST = {
    "burley": lambda: Burley(1.0, LENGTH_SCALE_MM.low),
    "gaussian": lambda: GaussianSum([GAUSSIAN_VARIANCE_MM2.low], [1.0]),
    "dipole": lambda: Dipole(DIPOLE_COEFFICIENT_PER_MM.high, DIPOLE_COEFFICIENT_PER_MM.high, 1.0),
}


@pytest.mark.parametrize("family", NARROWEST)
@pytest.mark.parametrize("geometry", ["ring", "sphere"])
def test_narrowest_profiles_bake_lambert(family, geometry):
    width = 64
    lut = bake_preintegrated(NARROWEST[family](), width, 4, geometry, 0.5)
    mu = 2.0 * (np.arange(width) + 0.5) / width - 1.0
    # float32 texels; a 1 um kernel on radii >= 2 mm moves D by < 1e-6.
    np.testing.assert_allclose(lut, np.broadcast_to(np.maximum(mu, 0.0)[None, :, None], lut.shape), atol=2e-6)


@pytest.mark.parametrize(("geometry", "mean"), [("ring", 1.0 / np.pi), ("sphere", 0.25)])
def test_widest_gaussian_on_the_most_curved_row_averages_the_cosine(geometry, mean):
    lut = bake_preintegrated(GaussianSum([GAUSSIAN_VARIANCE_MM2.high], [1.0]), 64, 4, geometry, CURVATURE_MAX_PER_MM)
    np.testing.assert_allclose(lut[-1], mean, atol=1e-6)


def test_widest_gaussian_zh_keeps_band_zero_only():
    lut = bake_zh(GaussianSum([GAUSSIAN_VARIANCE_MM2.high], [1.0]), 4, CURVATURE_MAX_PER_MM)
    np.testing.assert_allclose(lut[0, -1], DATA_LAMBERT_ZH[0], rtol=1e-6)
    np.testing.assert_allclose(lut[1:, -1], 0.0, atol=1e-6)


@pytest.mark.parametrize(
    "build",
    [
        lambda: Burley(1.0, LENGTH_SCALE_MM.low * (1 - 1e-9)),
        lambda: Burley(1.0, LENGTH_SCALE_MM.high * (1 + 1e-9)),
        lambda: GaussianSum([GAUSSIAN_VARIANCE_MM2.low * (1 - 1e-9)], [1.0]),
        lambda: Dipole(DIPOLE_COEFFICIENT_PER_MM.high * (1 + 1e-9), 1.0, 1.3),
        lambda: Dipole(0.1, 1.0, 2.0 + 1e-9),
        lambda: bake_preintegrated("dEon2007", 4, 4, "ring", CURVATURE_MAX_PER_MM * (1 + 1e-9)),
    ],
    ids=["burley-d-low", "burley-d-high", "variance-low", "dipole-sigma-high", "eta-high", "kappa-max-high"],
)
def test_just_outside_the_ranges_is_refused_with_the_range_in_the_message(build):
    with pytest.raises(DermisError, match=r"\[|\("):
        build()
