"""Issue 9's accuracy targets on the built-in sphere scene, measured on frames the pipeline renders.

The exact answer for the sphere (albedo x light x the sphere's surface integral of the profile at
N . L, dermis.reference.sphere_quadrature) against each mode's linear frame with specular off
(dermis.render.accuracy). RMSE as a fraction of Lambert's, and the red/green ratio just before the
terminator as a multiple of Lambert's. Small frames (128 px) keep llvmpipe quick; the numbers move
by ~0.01-0.03 between 128 and 192 px (benchmarks/render_accuracy.py prints the full table beside
issue 9's targets). The target of 0.3 for the best screen-space mode is not met (ssss ~0.49,
ssss_disk ~0.39): only what is met is asserted here.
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
    """At its default budget (64 taps) the disk measures ~0.39 at 128 px (the exact integral over
    the visible pixels, the limit of any screen-space pass, ~0.30)."""
    assert _fraction(errors, "ssss_disk") <= 0.45


@pytest.mark.parametrize("radius", [25.0, 80.0])
def test_disk_mode_no_worse_than_lambert_on_large_spheres(renderer, radius):
    """Where the profile covers a few pixels the disk must converge to Lambert, not add noise."""
    from dermis.reference.view import light_direction
    from dermis.report.frames import sphere_scene

    scene = sphere_scene(radius, light_dir=light_direction(45.0))
    errors = sphere_frame_errors(["ssss_disk"], size=96, scene=scene, renderer=renderer)
    assert _fraction(errors, "ssss_disk") <= 0.8
