"""Float32 decimal text: exact round trip, shortest digits, always a float literal."""

import json
import re

import numpy as np
import pytest

from dermis.io.float_text import float32_json, float32_json_list, float32_text


@pytest.mark.parametrize(
    "value, text",
    [
        (0.0, "0.0"),
        (1.0, "1.0"),
        (0.1, "0.1"),
        (-2.5, "-2.5"),
        (1 / 3, "0.33333334"),
        (65504.0, "65504.0"),
        (1e-5, "1.0e-05"),
        (3.0e38, "3.0e+38"),
    ],
)
def test_known_spellings(value, text):
    assert float32_text(value) == text


def test_random_float32_round_trip_exactly():
    rng = np.random.default_rng(11)
    bits = rng.integers(0, 2**32, size=20000, dtype=np.uint64).astype(np.uint32)
    values = bits.view(np.float32)
    values = values[np.isfinite(values)]
    for value in values:
        text = float32_text(value)
        assert np.float32(text) == value
        assert "." in text or "e" in text
        digits = re.sub(r"e.*$", "", text).replace("-", "").replace(".", "").lstrip("0")
        assert len(digits.rstrip("0")) <= 9


def test_float64_input_is_rounded_to_nearest_float32():
    value = 0.1 + 1e-12
    assert np.float32(float32_text(value)) == np.float32(value)


def test_json_value_round_trips():
    for value in np.float32([0.1, 1 / 3, 1e-7, 123456.78]):
        assert np.float32(json.loads(json.dumps(float32_json(value)))) == value


def test_json_list_matches_single_values_and_text():
    values = np.random.default_rng(2).normal(size=(3, 4)).astype(np.float32) * np.float32(1e-3)
    listed = float32_json_list(values)
    assert listed == [float32_json(v) for v in values.ravel()]
    assert [float(float32_text(v)) for v in values.ravel()] == listed


def test_independent_of_numpy_print_options():
    with np.printoptions(legacy="1.13", precision=3):
        assert float32_text(1 / 3) == "0.33333334"
        assert float32_json(1 / 3) == 0.33333334
