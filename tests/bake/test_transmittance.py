"""Transmittance LUT: the published closed forms, monotonicity, layout, input checks."""

import numpy as np
import pytest

import dermis
from _published import DEON2007_VARIANCES, DEON2007_WEIGHTS
from dermis.bake.transmittance import bake_transmittance


def test_gaussian_sum_follows_jimenez_2010():
    # Jimenez et al. 2010, eq. 4: T(d) = sum_i w_i exp(-d^2 / v_i) with the d'Eon variances/weights.
    variances, weights = DEON2007_VARIANCES, DEON2007_WEIGHTS
    size, top = 64, 6.0
    lut = bake_transmittance("dEon2007", size, top)
    t = top * (np.arange(size) + 0.5) / size
    expected = np.exp(-(t[:, None] ** 2) / variances) @ weights
    np.testing.assert_allclose(lut, expected, rtol=1e-6, atol=1e-30)


def test_burley_follows_christensen_burley_2015():
    # T(t) = (A/4)(exp(-t/d) + 3 exp(-t/3d)) with HDRP's skin: A = 1, d = (0.7569, 0.3216, 0.2) mm.
    d = np.array([0.7569, 0.3216, 0.2])
    size, top = 33, 8.15
    lut = bake_transmittance("burley-hdrp", size)
    t = (top * (np.arange(size) + 0.5) / size)[:, None]
    np.testing.assert_allclose(lut, 0.25 * (np.exp(-t / d) + 3 * np.exp(-t / (3 * d))), rtol=1e-6)


@pytest.mark.parametrize("name", ["dEon2007", "burley-hdrp", "burley-ue4"])
def test_non_increasing_and_bounded(name):
    lut = bake_transmittance(name, 256, 10.0)
    assert lut.shape == (256, 3) and lut.dtype == np.float32
    assert np.all(np.diff(lut, axis=0) <= 0.0)
    assert np.all(lut >= 0.0) and np.all(lut <= dermis.profile(name).total_reflectance() + 1e-7)
    assert np.all(np.isfinite(lut))


def test_first_texel_is_at_half_a_texel():
    lut = bake_transmittance("burley-hdrp", 4, 8.0)
    np.testing.assert_allclose(lut[0], dermis.profile("burley-hdrp").transmittance(1.0), rtol=1e-6)


@pytest.mark.parametrize(
    "size, top", [(0, 1.0), (8193, 1.0), (2.5, 1.0), (8, 0.0), (8, -2.0), (8, float("inf")), (8, "x")]
)
def test_bad_input_raises_dermis_error(size, top):
    with pytest.raises(dermis.DermisError):
        bake_transmittance("dEon2007", size, top)


def test_public_name_resolves_lazily():
    assert dermis.bake_transmittance is bake_transmittance
