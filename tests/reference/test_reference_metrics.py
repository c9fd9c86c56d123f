"""Tone map, CIEDE2000 and image comparison."""

import numpy as np
import pytest

from dermis.errors import DermisError
from dermis.reference.metrics import (
    compare_images,
    delta_e2000,
    lab_from_display,
    tone_map,
)


def test_tone_map_known_values():
    values = tone_map(np.array([[0.0, 1.0, 2.0], [0.5, 0.001, -1.0]]), exposure=1.0)
    # sRGB OETF: 12.92 x below 0.0031308, else 1.055 x^(1/2.4) - 0.055 (IEC 61966-2-1).
    assert values[0] == pytest.approx([0.0, 1.0, 1.0])
    assert values[1] == pytest.approx([1.055 * 0.5 ** (1 / 2.4) - 0.055, 0.01292, 0.0])
    assert tone_map([0.25, 0.25, 0.25], exposure=4.0) == pytest.approx([1.0, 1.0, 1.0])
    with pytest.raises(DermisError):
        tone_map([0.5, 0.5, 0.5], exposure=0.0)


def test_lab_of_white_and_mid_grey():
    # a* and b* of neutrals are off by < 0.02 because the sRGB matrix and the D65 white point
    # are rounded differently in their standards.
    lab = lab_from_display(tone_map(np.array([[1.0, 1.0, 1.0], [0.18, 0.18, 0.18]])))
    assert lab[0] == pytest.approx([100.0, 0.0, 0.0], abs=0.02)
    assert lab[:, 0] == pytest.approx([100.0, 116.0 * 0.18 ** (1.0 / 3.0) - 16.0], abs=2e-3)  # CIE 1976 L*
    assert np.abs(lab[1, 1:]).max() < 0.02


def test_delta_e2000_identical_is_zero():
    image = np.random.default_rng(1).uniform(0.0, 1.2, (5, 7, 3))
    assert np.all(delta_e2000(image, image) == 0.0)


def test_delta_e2000_of_neutral_pair_by_hand():
    # For neutral colours CIEDE2000 reduces to |dL| / S_L, S_L = 1 + 0.015 (Lm - 50)^2 /
    # sqrt(20 + (Lm - 50)^2) (Sharma et al. 2005, eq. 13): white (L 100) against 18 % grey
    # (L 49.496108) gives 50.503892 / 1.365284 = 36.990944.
    value = delta_e2000(np.array([1.0, 1.0, 1.0]), np.array([0.18, 0.18, 0.18]))
    assert float(value) == pytest.approx(36.990944, abs=2e-3)


def test_colour_science_matches_sharma_test_pair():
    # Sharma, Wu & Dalal (2005), supplementary test data, pair 1: dE00 = 2.0425.
    import colour

    value = colour.delta_E([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], method="CIE 2000")
    assert float(value) == pytest.approx(2.0425, abs=1e-4)


def test_compare_image_with_itself_is_zero_and_detects_an_offset():
    mask = np.zeros((8, 8), dtype=bool)
    mask[2:6, 2:6] = True
    image = np.random.default_rng(0).uniform(0.0, 1.0, (8, 8, 3))
    same = compare_images(image, image, mask)
    assert same == {"rmse": 0.0, "max_abs": 0.0, "mean_de2000": 0.0}
    shifted = image.copy()
    shifted[3, 3, 1] += 0.2
    shifted[0, 0] += 5.0  # outside the mask: ignored
    errors = compare_images(shifted, image, mask)
    assert errors["max_abs"] == pytest.approx(0.2)
    assert errors["rmse"] == pytest.approx(np.sqrt(0.04 / 48.0))
    assert errors["mean_de2000"] > 0.0


def test_compare_rejects_mismatched_shapes():
    with pytest.raises(DermisError):
        compare_images(np.zeros((4, 4, 3)), np.zeros((4, 5, 3)), np.ones((4, 4), bool))
    with pytest.raises(DermisError):
        compare_images(np.zeros((4, 4, 3)), np.zeros((4, 4, 3)), np.zeros((4, 4), bool))
