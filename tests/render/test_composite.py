"""The composite pass: display = sRGB(ACES fitted(linear * 2^EV)), 8-bit, against a CPU evaluation.

The tone curve is Narkowicz (2015), "ACES Filmic Tone Mapping Curve":
f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14); sRGB from dermis.io.srgb_encode
(IEC 61966-2-1). Tolerance: one 8-bit level (float32 pow on the GPU, rounding at .5).
"""

from __future__ import annotations

import numpy as np
import pytest

from dermis.io import srgb_encode
from dermis.profiles import profile
from dermis.render.pipeline import render
from dermis.render.scene import load_scene


def _aces(x):
    return np.clip(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)


@pytest.mark.parametrize("exposure", [0.0, 1.5])
def test_display_is_the_tone_mapped_linear_frame(renderer, exposure):
    scene = load_scene("sphere").with_settings(exposure=exposure)
    result = render(renderer, scene, "preintegrated", False, "none", 64, profile("dEon2007"))
    expected = np.round(srgb_encode(_aces(result.linear.astype(np.float64) * 2.0**exposure)) * 255.0)
    difference = np.abs(result.display.astype(np.int16) - expected)
    assert difference.max() <= 1
    assert result.display.max() > 200


def test_background_is_the_scene_background(renderer):
    scene = load_scene("sphere")
    result = render(renderer, scene, "lambert", False, "none", 32, profile("dEon2007"))
    np.testing.assert_allclose(result.linear[0, 0], scene.settings.background, rtol=1e-6)
