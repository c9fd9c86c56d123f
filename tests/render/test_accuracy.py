"""Issue 9's accuracy targets on the built-in sphere scene, measured on frames the pipeline renders.

The exact answer for the sphere (albedo x light x the sphere's surface integral of the profile at
N . L, dermis.reference.sphere_quadrature) against each mode's linear frame with specular off
(dermis.render.accuracy). RMSE as a fraction of Lambert's, and the red/green ratio just before the
terminator as a multiple of Lambert's. Small frames (128 px) keep llvmpipe quick; the numbers move
by ~0.01-0.03 between 128 and 192 px (benchmarks/render_accuracy.py prints the full table).
"""

from __future__ import annotations

import pytest

from dermis.render.accuracy import sphere_frame_errors

SIZE = 128


@pytest.fixture(scope="module")
def errors(renderer):
    return sphere_frame_errors(
        ["preintegrated", "ssss", "ssss_disk", ("preintegrated sphere", "preintegrated", {"lut_geometry": "sphere"})],
        size=SIZE,
        renderer=renderer,
    )


def _fraction(errors, label):
    return errors[label].rmse / errors["lambert"].rmse


def test_ssss_with_defaults_halves_lamberts_error(errors):
    assert _fraction(errors, "ssss") <= 0.5


def test_preintegrated_sphere_lut_stays_exact(errors):
    assert _fraction(errors, "preintegrated sphere") <= 0.1


@pytest.mark.parametrize("mode", ["preintegrated", "ssss", "ssss_disk"])
def test_red_past_the_terminator(errors, mode):
    assert errors[mode].red_ratio >= 1.05 * errors["lambert"].red_ratio


def test_disk_mode_beats_lambert_clearly(errors):
    """At its default budget (64 samples) the disk's noise keeps it near 0.57 (0.33 at 1024)."""
    assert _fraction(errors, "ssss_disk") <= 0.65


@pytest.mark.xfail(strict=True, reason="not met yet: the best screen-space mode reaches ~0.48 (ssss)")
def test_best_screen_space_mode_within_three_tenths(errors):
    assert min(_fraction(errors, "ssss"), _fraction(errors, "ssss_disk")) <= 0.3
