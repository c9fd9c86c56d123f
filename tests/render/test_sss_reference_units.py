"""dermis's separable pass against SeparableSSS.h's step formula, for the unit conversion the docs give.

SSSSBlurPS (Jimenez et al. 2015 reference code) offsets tap i by
    k_i.a * sssWidth / (3 tan(fovy / 2) linearDepth)
texture units, the same along both axes. dermis.bake.kernel and dermis.reference.models state that
this equals dermis's physical step (offsets in mm on the surface, sss_width = 1) when
sssWidth = 1.5 mm. On a square view (where the reference's missing aspect factor is 1) the two
passes must then put a line of light in the same place; with the formerly documented 3 mm they
would differ by a factor of two in width.
"""

from __future__ import annotations

import math

import numpy as np

from dermis.bake.kernel import bake_kernel
from dermis.render.pipeline import blur_image

SIZE = 96
DEPTH_MM = 120.0
FOV_Y = 20.0
LINE = 48
REFERENCE_SSS_WIDTH_MM = 1.5


def test_dermis_pass_equals_ssssblurps_at_the_documented_sss_width(renderer):
    kernel = bake_kernel(17).astype(np.float64)
    image = np.zeros((SIZE, SIZE, 3), np.float32)
    image[:, LINE] = 1.0
    depth = np.full((SIZE, SIZE), DEPTH_MM, np.float32)
    blurred = blur_image(renderer, image, depth, np.ones((SIZE, SIZE), bool), kernel, FOV_Y, sss_width=1.0)
    # SSSSBlurPS's step in pixels per kernel unit, horizontally (strength alpha = 1).
    step_px = REFERENCE_SSS_WIDTH_MM / (3.0 * math.tan(math.radians(FOV_Y) / 2.0) * DEPTH_MM) * SIZE
    shifted = np.arange(SIZE)[:, None] - LINE + kernel[None, :, 3] * step_px
    expected = np.clip(1.0 - np.abs(shifted), 0.0, None) @ kernel[:, :3]
    np.testing.assert_allclose(blurred[SIZE // 2], expected, atol=1e-5)
