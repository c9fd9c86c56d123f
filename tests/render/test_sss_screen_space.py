"""The surface-following separable pass (mode ssss) and the disk pass (mode ssss_disk) on given images.

Each pass runs alone on synthetic G-buffers and is compared with a NumPy evaluation of the same
weighted sum (tests/render/_sss_cpu.py); on a flat plane facing the camera the separable pass must
reproduce the profile's own kernel (dermis.bake.kernel.kernel_from_profile, an independent
integration of the same marginal), and on a tilted plane its taps must follow the surface.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from _sss_cpu import Screen, disk, separable_surface
from dermis.bake.kernel import kernel_from_profile
from dermis.profiles import profile
from dermis.render.pipeline import disk_blur_image, surface_blur_image
from dermis.render.tables import sss_tables

FOV_Y = 20.0
DEPTH_MM = 60.0


def _scene(size=64):
    """A tilted plane with a bump and a raised square (a silhouette), a smooth random light field."""
    rng = np.random.default_rng(7)
    y, x = np.mgrid[0:size, 0:size] / size
    depth = DEPTH_MM + 8.0 * x + 3.0 * np.exp(-((x - 0.4) ** 2 + (y - 0.6) ** 2) / 0.02)
    depth[40:52, 10:22] -= 6.0  # a block 6 mm nearer: real depth discontinuities
    skin = np.ones((size, size), bool)
    skin[:, 58:] = False
    skin[5:9, 30:45] = False
    low = rng.random((8, 8, 3))
    image = np.kron(low, np.ones((size // 8, size // 8, 1)))
    image = image + 0.5 * np.sin(14.0 * x)[..., None]
    image = np.clip(image, 0.0, None).astype(np.float32)
    # view-space normals of the depth field (for the disk's area factor)
    gy, gx = np.gradient(depth)
    mm = 2.0 * depth * math.tan(math.radians(FOV_Y) / 2.0) / size
    normals = np.stack([gx / mm, -gy / mm, np.ones_like(depth)], axis=-1)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    return image, depth.astype(np.float32), skin, normals.astype(np.float32)


def test_separable_pass_equals_its_numpy_evaluation(renderer):
    image, depth, skin, _ = _scene()
    deon = profile("dEon2007")
    gpu = surface_blur_image(renderer, image, depth, skin, deon, FOV_Y, taps=25)
    cpu = separable_surface(Screen(image, depth, skin, FOV_Y), sss_tables(deon), taps=25)
    # float32 positions against float64: the weights agree to ~1e-6 of the light's scale
    np.testing.assert_allclose(gpu, cpu, atol=2e-5 * image.max())
    assert np.abs(gpu - image)[skin].max() > 0.05, "the pass must move light"
    np.testing.assert_array_equal(gpu[~skin], image[~skin])


def test_disk_pass_equals_its_numpy_evaluation(renderer):
    image, depth, skin, normals = _scene()
    deon = profile("dEon2007")
    gpu = disk_blur_image(renderer, image, depth, skin, normals, deon, FOV_Y)
    cpu = disk(Screen(image, depth, skin, FOV_Y, normals), sss_tables(deon))
    difference = np.abs(gpu - cpu)[skin]
    # A tap that lands exactly on a texel edge may take the other texel in float32: allow a few.
    assert np.percentile(difference, 99) < 1e-4 * image.max()
    assert np.mean(difference > 1e-3 * image.max()) < 0.005
    assert np.abs(gpu - image)[skin].max() > 0.05, "the pass must move light"


@pytest.mark.parametrize("taps", [11, 25])
def test_flat_plane_facing_the_camera_reproduces_the_profile_kernel(renderer, taps):
    """On a plane at one depth every tap sits its offset away in 3-D, so the weights are the
    kernel's cell integrals: a line of light spreads exactly like kernel_from_profile's kernel."""
    width, height, line = 160, 32, 80
    deon = profile("dEon2007")
    image = np.zeros((height, width, 3), np.float32)
    image[:, line] = 1.0
    depth = np.full((height, width), 100.0, np.float32)
    row = surface_blur_image(renderer, image, depth, np.ones((height, width), bool), deon, FOV_Y, taps)[height // 2]
    kernel = kernel_from_profile(deon, taps).astype(np.float64)
    scale = height / (2.0 * 100.0 * math.tan(math.radians(FOV_Y) / 2.0))
    shifted = np.arange(width)[:, None] - line + kernel[None, :, 3] * scale
    expected = np.clip(1.0 - np.abs(shifted), 0.0, None) @ kernel[:, :3]
    np.testing.assert_allclose(row, expected, atol=2e-4)


def test_taps_follow_a_tilted_plane(renderer):
    """A plane turned 60 degrees about the vertical axis: its points 1 mm apart on the surface are
    0.5 mm apart on screen, so a vertical line of light spreads over half the pixels it covers on
    a plane facing the camera (a screen-space kernel would spread it over the same pixels)."""
    width, height, line = 96, 48, 48
    deon = profile("dEon2007")
    image = np.zeros((height, width, 3), np.float32)
    image[:, line] = 1.0
    tan_half = math.tan(math.radians(FOV_Y) / 2.0)
    # view-space x = k z with k = aspect tan(fovy/2) (2u - 1); the plane z = 40 + tan(60) x
    u = (np.arange(width) + 0.5) / width
    k = width / height * tan_half * (2.0 * u - 1.0)
    k -= k[line]
    tilted = np.broadcast_to(40.0 / (1.0 - math.tan(math.radians(60.0)) * k), (height, width)).astype(np.float32)
    facing = np.full((height, width), 40.0, np.float32)
    mask = np.ones((height, width), bool)
    spreads = []
    for depth in (facing, tilted):
        row = surface_blur_image(renderer, image, depth, mask, deon, FOV_Y, 25)[height // 2, :, 0]
        spreads.append(np.sqrt((row * (np.arange(width) - line) ** 2).sum() / row.sum()))
    assert spreads[0] > 3.0, "the kernel must cover several pixels"
    assert spreads[1] == pytest.approx(0.5 * spreads[0], rel=0.1)


def test_silhouette_stops_the_walk(renderer):
    """Light on a surface 20 mm behind the centre's never reaches it (beyond r_max in 3-D)."""
    width, height = 96, 16
    deon = profile("dEon2007")
    image = np.zeros((height, width, 3), np.float32)
    image[:, 50:] = 1.0
    depth = np.full((height, width), 60.0, np.float32)
    depth[:, 50:] = 80.0
    blurred = surface_blur_image(renderer, image, depth, np.ones((height, width), bool), deon, FOV_Y, 25)
    assert np.all(blurred[:, :50] == 0.0)
    # the far surface keeps its own light (its walk towards the edge stops too)
    np.testing.assert_allclose(blurred[:, 52:], 1.0, atol=1e-5)


def test_disk_pass_keeps_a_pixel_the_profile_fits_inside(renderer):
    """A profile narrower than a pixel leaves every pixel its own light: the Lambert limit, no noise."""
    image, depth, skin, normals = _scene()
    gpu = disk_blur_image(renderer, image, depth, skin, normals, profile("dEon2007"), FOV_Y, sss_width=0.02)
    np.testing.assert_array_equal(gpu, image)


def test_disk_pass_keeps_linear_light_on_a_plane_facing_the_camera(renderer):
    """On a plane at one depth each group of taps is point-symmetric with equal weights, so light
    that changes linearly across the plane is its own blur, whatever the per-pixel rotation."""
    size, depth_mm = 96, 100.0
    y, x = np.mgrid[0:size, 0:size].astype(np.float64)
    ramp = np.stack([1.0 + 0.02 * x + 0.01 * y, 2.0 - 0.01 * x, 0.5 + 0.015 * y], axis=-1).astype(np.float32)
    depth = np.full((size, size), depth_mm, np.float32)
    normals = np.broadcast_to(np.float32([0.0, 0.0, 1.0]), (size, size, 3))
    deon = profile("dEon2007")
    gpu = disk_blur_image(renderer, ramp, depth, np.ones((size, size), bool), normals, deon, FOV_Y)
    reach = math.ceil(sss_tables(deon).radius_max * size / (2.0 * depth_mm * math.tan(math.radians(FOV_Y) / 2.0)))
    inner = (slice(reach + 1, size - reach - 1),) * 2
    assert reach < size // 3, "the test needs pixels whose taps all stay on screen"
    np.testing.assert_allclose(gpu[inner], ramp[inner], rtol=2e-5)


@pytest.mark.parametrize("width", [0.0, 1e-9])
def test_zero_width_leaves_every_pixel_its_own_light(renderer, width):
    """sss_width 0 (accepted by scene files and --sss-width) is no scattering at all: both passes
    return the image itself, not NaN (the separable pass divided by r_max = 0)."""
    image, depth, skin, normals = _scene()
    deon = profile("dEon2007")
    separable = surface_blur_image(renderer, image, depth, skin, deon, FOV_Y, taps=25, sss_width=width)
    assert np.all(np.isfinite(separable))
    np.testing.assert_allclose(separable, image, rtol=1e-6, atol=1e-6 * image.max())
    disk_ = disk_blur_image(renderer, image, depth, skin, normals, deon, FOV_Y, sss_width=width)
    np.testing.assert_array_equal(disk_, image)
