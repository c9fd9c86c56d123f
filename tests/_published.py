"""Published data the tests check dermis against, typed here from the papers rather than imported
from dermis (a mistyped constant in the package must not hide in its own test).

Imported as ``from _published import ...`` (``pythonpath = ["tests"]`` in pyproject.toml).
"""

from __future__ import annotations

import numpy as np

#: d'Eon & Luebke 2007, "Advanced Techniques for Realistic Real-Time Skin Rendering" (GPU Gems 3,
#: ch. 14, fig. 14-13): the six Gaussian variances of the three-layer skin profile, mm^2, shape (6,).
DEON2007_VARIANCES = np.array([0.0064, 0.0484, 0.187, 0.567, 1.99, 7.41])

#: The same figure's weights per variance (rows) and RGB channel (columns), shape (6, 3).
DEON2007_WEIGHTS = np.array(
    [
        [0.233, 0.455, 0.649],
        [0.100, 0.336, 0.344],
        [0.118, 0.198, 0.000],
        [0.113, 0.007, 0.007],
        [0.358, 0.004, 0.000],
        [0.078, 0.000, 0.000],
    ]
)

# Shared by several test modules: read-only, so that no test can change what another one checks.
for _array in (DEON2007_VARIANCES, DEON2007_WEIGHTS):
    _array.setflags(write=False)
