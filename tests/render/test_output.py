"""Writing frames (dermis.render.output): a frame that is not finite is refused in one line, in both formats."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from dermis.errors import DermisError
from dermis.render.output import write_frame


@pytest.mark.parametrize("name", ["frame.png", "frame.exr"])
def test_a_frame_with_nan_is_refused_and_nothing_is_written(tmp_path, name):
    # A NaN pixel is a renderer fault (sss_width 0 once gave them): the 8-bit PNG would hide it as a
    # plausible colour, and the EXR writer's message spoke of a bake.
    linear = np.full((4, 4, 3), 0.5, np.float32)
    linear[1, 2, 0] = np.nan
    result = SimpleNamespace(linear=linear, display=np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(DermisError, match="rendered frame"):
        write_frame(result, tmp_path / name)
    assert list(tmp_path.iterdir()) == []
