"""Turning an environment's SH about +Y: against analytic lights turned by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dermis.sh import sh_cone_light, sh_evaluate
from dermis.sh.rotation import sh_rotate_y


def turned(direction, degrees: float) -> np.ndarray:
    """``direction`` turned about +Y, right-handed (+Z towards +X)."""
    a = math.radians(degrees)
    x, y, z = direction
    return np.array([math.cos(a) * x + math.sin(a) * z, y, -math.sin(a) * x + math.cos(a) * z])


@pytest.mark.parametrize("degrees", [0.0, 37.0, 90.0, -135.0, 360.0])
def test_a_turned_light_is_the_light_of_the_turned_direction(degrees):
    direction = np.array([0.3, 0.5, 0.81])
    direction /= np.linalg.norm(direction)
    light = sh_cone_light(direction, [1.0, 0.5, 0.25], half_angle=0.4)
    expected = sh_cone_light(turned(direction, degrees), [1.0, 0.5, 0.25], half_angle=0.4)
    np.testing.assert_allclose(sh_rotate_y(light, degrees), expected, atol=1e-12)


def test_plus_z_turns_towards_plus_x():
    light = sh_cone_light([0.0, 0.0, 1.0], 1.0, half_angle=0.3)
    values = sh_evaluate(sh_rotate_y(light, 90.0), np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]]))
    # The light now shines from +X (band-2 ringing leaves a few per cent elsewhere).
    assert values[0, 0] > 3 * max(abs(values[1, 0]), abs(values[2, 0]))


def test_turning_about_the_up_axis_keeps_the_up_down_balance():
    rng = np.random.default_rng(3)
    sh = rng.normal(size=(9, 3))
    turned_sh = sh_rotate_y(sh, 71.0)
    # Band 0 and the zonal harmonics about +Y are unchanged: evaluate at the poles.
    poles = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])
    np.testing.assert_allclose(sh_evaluate(turned_sh, poles), sh_evaluate(sh, poles), atol=1e-12)
    np.testing.assert_allclose(turned_sh[0], sh[0], atol=1e-12)
