"""dermis.validation's one policy for numbers, tested directly (the campaign tests its use)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dermis import DermisError
from dermis.validation import Range, choice, count, direction, real, reals, rgb, seed

UNIT = Range(0.0, 1.0, "mm", low_open=True)


@pytest.mark.parametrize("value", [0.5, 1, np.float32(0.25), np.float64(1.0), np.int64(1), np.array(0.5)])
def test_real_accepts_python_and_numpy_reals(value):
    assert real(value, "x", UNIT) == float(value)


@pytest.mark.parametrize(
    "value", [True, np.bool_(True), "0.5", None, 0.5 + 0j, math.nan, math.inf, [0.5], np.array([0.5])]
)
def test_real_refuses_everything_else(value):
    with pytest.raises(DermisError, match=r"x must be a finite number in \(0, 1\] mm"):
        real(value, "x", UNIT)


@pytest.mark.parametrize("value", [0.0, -1e-300, 1.0 + 1e-15])
def test_real_range_ends_follow_the_interval(value):
    with pytest.raises(DermisError, match=r"\(0, 1\] mm"):
        real(value, "x", UNIT)
    assert real(1.0, "x", UNIT) == 1.0


@pytest.mark.parametrize("value", [16.0, np.float64(16), "16", True, None, 16 + 0j])
def test_counts_are_integers_only(value):
    with pytest.raises(DermisError, match=r"n must be an integer in 1\.\.64"):
        count(value, "n", 1, 64)
    assert count(np.int32(16), "n", 1, 64) == 16


@pytest.mark.parametrize(
    "value", [None, "abc", [1 + 2j], [True, False], [[1.0, 2.0], [3.0]], [None, 1.0], np.array(["a"]), [math.nan]]
)
def test_arrays_must_be_finite_real_numbers(value):
    with pytest.raises(DermisError):
        reals(value, "a")


def test_arrays_shape_and_bounds():
    np.testing.assert_array_equal(reals([[1, 2, 3]], "a", shape=(-1, 3)), [[1.0, 2.0, 3.0]])
    with pytest.raises(DermisError, match=r"shape \(n, 3\)"):
        reals([[1, 2]], "a", shape=(-1, 3))
    with pytest.raises(DermisError, match=r"must lie in \(0, 1\] mm, got 2"):
        reals([0.5, 2.0], "a", UNIT)
    with pytest.raises(DermisError, match="at least 1"):
        reals([], "a")


def test_rgb_broadcasts_one_number_and_refuses_two():
    np.testing.assert_array_equal(rgb(0.5, "c"), [0.5, 0.5, 0.5])
    with pytest.raises(DermisError, match="one number or three"):
        rgb([0.5, 0.5], "c")


def test_seeds_choices_and_directions():
    assert seed(0) == 0 and seed(2**63 - 1) == 2**63 - 1
    for bad in (-1, 2**63, 1.0):
        with pytest.raises(DermisError):
            seed(bad)
    assert choice("ring", "geometry", ("ring", "sphere")) == "ring"
    with pytest.raises(DermisError, match="one of ring, sphere"):
        choice(["ring"], "geometry", ("ring", "sphere"))
    np.testing.assert_allclose(direction([0.0, 3.0, 4.0], "d"), [0.0, 0.6, 0.8])
    with pytest.raises(DermisError, match="non-zero"):
        direction([0.0, 0.0, 0.0], "d")


def test_messages_are_one_short_line():
    with pytest.raises(DermisError) as caught:
        real("line one\nline two" * 100, "x", UNIT)
    assert "\n" not in str(caught.value) and len(str(caught.value)) < 200
