"""The separable SSS pass on a flat plane lit by a thin line of light reproduces the kernel.

A one-pixel-wide vertical line of unit diffuse light on a plane at constant depth: the vertical
pass leaves a vertical line unchanged (each channel's weights sum to 1, clamp-to-edge at the
borders), so the result across the line is the horizontal pass alone,
    I(c) = sum_i k_i tent(c - c0 + o_i s),
with o_i the kernel's offsets (mm), s = sss_width H / (2 depth tan(fovy/2)) pixels per mm and
tent the bilinear filter's response to a one-texel line. The kernel is the input (baked by
dermis.bake.kernel); the shader is what is tested. Tolerance 1e-5 (float32 filtering).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dermis.bake.kernel import bake_kernel, kernel_from_profile
from dermis.render.pipeline import blur_image

WIDTH, HEIGHT = 160, 32
DEPTH_MM = 100.0
FOV_Y = 20.0
LINE = 80


def _expected_line(kernel, scale_px_per_mm):
    columns = np.arange(WIDTH)[:, None]
    shifted = columns - LINE + kernel[None, :, 3] * scale_px_per_mm
    tent = np.clip(1.0 - np.abs(shifted), 0.0, None)  # (W, taps)
    return tent @ kernel[:, :3]  # (W, 3)


@pytest.mark.parametrize("taps", [11, 17, 25])
def test_line_of_light_reproduces_the_profile_kernel(renderer, taps):
    kernel = kernel_from_profile("dEon2007", taps).astype(np.float64)
    image = np.zeros((HEIGHT, WIDTH, 3), np.float32)
    image[:, LINE] = 1.0
    depth = np.full((HEIGHT, WIDTH), DEPTH_MM, np.float32)
    blurred = blur_image(renderer, image, depth, np.ones((HEIGHT, WIDTH), bool), kernel, FOV_Y, sss_width=1.0)
    scale = HEIGHT / (2.0 * DEPTH_MM * math.tan(math.radians(FOV_Y) / 2.0))
    expected = _expected_line(kernel, scale)
    row = blurred[HEIGHT // 2]
    np.testing.assert_allclose(row, expected, atol=1e-5)
    # Every row is the same (the vertical pass does not change a vertical line) ...
    np.testing.assert_allclose(blurred, np.broadcast_to(row, blurred.shape), atol=1e-5)
    # ... and the blur conserves energy in every channel.
    np.testing.assert_allclose(row.sum(axis=0), 1.0, atol=1e-4)
    # Red scatters furthest: its spread (second moment) is the largest.
    x = np.arange(WIDTH) - LINE
    spread = (row * x[:, None] ** 2).sum(axis=0)
    assert spread[0] > spread[1] > spread[2] > 0


def test_width_scales_with_depth(renderer):
    """A surface twice as far covers half the pixels: the same blur in mm, half in pixels."""
    kernel = bake_kernel(17).astype(np.float64)
    image = np.zeros((HEIGHT, WIDTH, 3), np.float32)
    image[:, LINE] = 1.0
    mask = np.ones((HEIGHT, WIDTH), bool)
    x = np.arange(WIDTH) - LINE
    spreads = []
    for depth_mm in (10.0, 20.0):
        row = blur_image(renderer, image, np.full((HEIGHT, WIDTH), depth_mm), mask, kernel, FOV_Y, 0.5)[HEIGHT // 2]
        scale = 0.5 * HEIGHT / (2.0 * depth_mm * math.tan(math.radians(FOV_Y) / 2.0))
        np.testing.assert_allclose(row, _expected_line(kernel, scale), atol=1e-5)
        spreads.append((row[:, 0] * x**2).sum())
    assert spreads[0] > 2.0 * spreads[1]


def test_follow_surface_stops_blur_across_depth_edges(renderer):
    """Taps on a surface 5 mm behind the centre are pulled back to the centre colour.

    What still reaches the far surface comes through the bilinear footprint of taps that land
    within one texel of the edge (they read the far depth but a mix of the line's colour), as in
    the reference; it must be a small fraction of what crosses the edge without the test.
    """
    kernel = kernel_from_profile("dEon2007", 25).astype(np.float64)
    image = np.zeros((HEIGHT, WIDTH, 3), np.float32)
    image[:, LINE] = 1.0
    depth = np.full((HEIGHT, WIDTH), 10.0, np.float32)
    depth[:, LINE + 1 :] = 15.0
    mask = np.ones((HEIGHT, WIDTH), bool)
    following = blur_image(renderer, image, depth, mask, kernel, FOV_Y, follow_surface=1.0)[HEIGHT // 2]
    ignoring = blur_image(renderer, image, depth, mask, kernel, FOV_Y, follow_surface=0.0)[HEIGHT // 2]
    far_following = following[LINE + 1 :, 0].sum()
    far_ignoring = ignoring[LINE + 1 :, 0].sum()
    assert far_ignoring > 0.2
    assert far_following < 0.25 * far_ignoring
    assert following[: LINE + 1, 0].sum() > ignoring[: LINE + 1, 0].sum(), "rejected light stays on the near side"


def test_non_skin_pixels_are_left_alone(renderer):
    kernel = kernel_from_profile("dEon2007", 17).astype(np.float64)
    image = np.zeros((HEIGHT, WIDTH, 3), np.float32)
    image[:, LINE] = 1.0
    mask = np.ones((HEIGHT, WIDTH), bool)
    mask[:, : LINE - 1] = False
    blurred = blur_image(renderer, image, np.full((HEIGHT, WIDTH), DEPTH_MM), mask, kernel, FOV_Y)
    assert np.all(blurred[:, : LINE - 1] == 0.0)
    assert blurred[HEIGHT // 2, LINE + 2, 0] > 0.0


def test_ssss_mode_blurs_diffuse_only_and_keeps_its_energy(renderer):
    """On the sphere, the ssss frame's specular equals lambert's, and its diffuse holds the same
    light, moved: the total changes by under 3 % (follow-surface and the silhouette lose a little)."""
    from dermis.profiles import profile
    from dermis.render.pipeline import render
    from dermis.render.scene import load_scene

    scene = load_scene("sphere")
    lambert = render(renderer, scene, "lambert", False, "none", 96, profile("dEon2007"), aovs=True)
    ssss = render(renderer, scene, "ssss", False, "none", 96, profile("dEon2007"), aovs=True)
    np.testing.assert_array_equal(ssss.aovs["specular"], lambert.aovs["specular"])
    before = lambert.aovs["diffuse"].sum(axis=(0, 1))
    after = ssss.aovs["diffuse"].sum(axis=(0, 1))
    np.testing.assert_allclose(after, before, rtol=0.03)
    assert np.abs(ssss.aovs["diffuse"] - lambert.aovs["diffuse"]).max() > 0.01, "the blur must move light"
    skin = np.abs(ssss.aovs["albedo"][..., 3] - 1.0) < 0.5
    np.testing.assert_allclose(ssss.linear[skin], (ssss.aovs["diffuse"] + ssss.aovs["specular"])[skin], atol=2e-6)
