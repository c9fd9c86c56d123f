"""Golden images of the comparison sheets (rendered on Mesa llvmpipe).

Each case renders a sheet with :func:`dermis.render.compare` and compares it with
``tests/render/golden/<case>.png``: at most ``max_level`` 8-bit levels of difference anywhere and
at most ``max_fraction`` of the pixels differing by more than one level. A failing case writes
the rendered sheet, the golden one and a difference image magnified x16 into ``tests/_failures/``.

Regenerate the references (after a deliberate change; look at them before committing):

    DERMIS_REGENERATE_GOLDEN=1 .venv/bin/python -m pytest tests/render/test_golden.py

The captions use Pillow's bundled font, so a different Pillow version may move caption pixels;
the tolerance covers rasteriser differences, not font changes.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from dermis.render.compare import compare, write_sheet

GOLDEN = Path(__file__).parent / "golden"
FAILURES = Path(__file__).parents[1] / "_failures"
REGENERATE = os.environ.get("DERMIS_REGENERATE_GOLDEN") == "1"

#: name -> (scene, modes, keyword arguments, max_level, max_fraction)
CASES = {
    "sphere_modes": ("sphere", "lambert,ue4_preintegrated,preintegrated,ssss", {}, 3, 0.01),
    "ear_translucency": ("ear", "lambert,preintegrated,ssss", {"translucency": True}, 3, 0.01),
    "probe_skin_zh": ("probe-sphere", "lambert,ssss", {"probe": "skin-zh"}, 3, 0.01),
}


def _read_png(path: Path) -> np.ndarray:
    import png

    width, height, rows, info = png.Reader(filename=str(path)).asRGB8()
    return np.vstack([np.frombuffer(bytes(row), np.uint8) for row in rows]).reshape(height, width, 3)


@pytest.mark.parametrize("case", sorted(CASES))
def test_comparison_sheet_matches_golden(renderer, case):
    scene, modes, keywords, max_level, max_fraction = CASES[case]
    sheet = compare(scene, modes, size=96, **keywords).image
    golden_path = GOLDEN / f"{case}.png"
    if REGENERATE:
        GOLDEN.mkdir(exist_ok=True)
        write_sheet(sheet, golden_path)
    assert golden_path.is_file(), f"missing {golden_path}; regenerate with DERMIS_REGENERATE_GOLDEN=1"
    golden = _read_png(golden_path)
    assert sheet.shape == golden.shape, f"sheet {sheet.shape} vs golden {golden.shape}"
    difference = np.abs(sheet.astype(np.int16) - golden.astype(np.int16))
    fraction = float(np.mean(difference.max(axis=2) > 1))
    if difference.max() > max_level or fraction > max_fraction:
        FAILURES.mkdir(parents=True, exist_ok=True)
        write_sheet(sheet, FAILURES / f"{case}_rendered.png")
        write_sheet(golden, FAILURES / f"{case}_golden.png")
        write_sheet(np.clip(difference * 16, 0, 255).astype(np.uint8), FAILURES / f"{case}_diff.png")
        pytest.fail(
            f"{case}: max difference {int(difference.max())} levels (allowed {max_level}), "
            f"{fraction:.2%} of pixels off by > 1 (allowed {max_fraction:.2%}); images in {FAILURES}"
        )


def test_golden_comparison_detects_a_change(renderer):
    """The comparison can fail: a brighter exposure moves the sheet far beyond the tolerance."""
    from dermis.render.scene import load_scene

    scene, modes, keywords, max_level, _ = CASES["sphere_modes"]
    brighter = compare(load_scene(scene).with_settings(exposure=1.0), modes, size=96, **keywords).image
    golden = _read_png(GOLDEN / "sphere_modes.png")
    assert np.abs(brighter.astype(np.int16) - golden).max() > max_level
