"""sRGB transfer function against IEC 61966-2-1 at known points and against colour-science."""

import colour
import numpy as np
import pytest

from dermis.io.srgb import (
    CONSTANT_SRGB_ENCODED_THRESHOLD,
    CONSTANT_SRGB_LINEAR_THRESHOLD,
    srgb_decode,
    srgb_encode,
)


def iec_encode(value: float) -> float:
    """IEC 61966-2-1 eq. (5), written out here independently of the code under test."""
    return 12.92 * value if value <= 0.0031308 else 1.055 * value ** (1 / 2.4) - 0.055


def iec_decode(value: float) -> float:
    return value / 12.92 if value <= 0.04045 else ((value + 0.055) / 1.055) ** 2.4


@pytest.mark.parametrize(
    "linear",
    [0.0, 1e-6, 0.001, 0.0031308, 0.0031309, 0.01, 0.18, 0.5, 0.9, 1.0],
)
def test_encode_matches_iec_formula(linear):
    assert srgb_encode(linear) == pytest.approx(iec_encode(linear), rel=1e-15, abs=1e-17)


@pytest.mark.parametrize("encoded", [0.0, 0.02, 0.04045, 0.04046, 0.1, 0.5, 0.735, 1.0])
def test_decode_matches_iec_formula(encoded):
    assert srgb_decode(encoded) == pytest.approx(iec_decode(encoded), rel=1e-15, abs=1e-17)


def test_known_values():
    # End points are fixed by the curve; 12.92 * 0.0031308 = 0.04044994 at the linear threshold;
    # mid grey 0.18 encodes to about 0.4614 (a widely quoted value).
    assert srgb_encode(0.0) == 0.0
    assert srgb_encode(1.0) == pytest.approx(1.0, abs=1e-15)
    assert srgb_encode(CONSTANT_SRGB_LINEAR_THRESHOLD) == pytest.approx(0.040449936, abs=1e-9)
    assert srgb_encode(0.18) == pytest.approx(0.46135612950044164, abs=1e-12)
    assert srgb_decode(0.5) == pytest.approx(0.21404114048223255, abs=1e-12)


def test_thresholds_are_published_values_and_pieces_nearly_meet():
    assert CONSTANT_SRGB_LINEAR_THRESHOLD == 0.0031308
    assert CONSTANT_SRGB_ENCODED_THRESHOLD == 0.04045
    # Both pieces evaluated at the threshold agree to the precision of the published constants.
    below = 12.92 * CONSTANT_SRGB_LINEAR_THRESHOLD
    above = 1.055 * CONSTANT_SRGB_LINEAR_THRESHOLD ** (1 / 2.4) - 0.055
    assert abs(below - above) < 1e-7


def test_agrees_with_colour_science_over_unit_interval():
    values = np.linspace(0.0, 1.0, 10001)
    np.testing.assert_allclose(srgb_encode(values), colour.models.eotf_inverse_sRGB(values), atol=1e-12)
    np.testing.assert_allclose(srgb_decode(values), colour.models.eotf_sRGB(values), atol=1e-12)


def test_round_trip_and_monotonic():
    values = np.linspace(0.0, 1.0, 100001)
    np.testing.assert_allclose(srgb_decode(srgb_encode(values)), values, atol=1e-12)
    assert np.all(np.diff(srgb_encode(values)) > 0)


def test_array_shape_preserved():
    values = np.random.default_rng(3).random((4, 5, 3))
    assert srgb_encode(values).shape == (4, 5, 3)
    assert srgb_decode(values).shape == (4, 5, 3)
