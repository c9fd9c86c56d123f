"""Suite-wide settings of the dermis tests.

Numerical tolerances follow one policy, written down and implemented in ``tests/_tolerance.py``
(float64 cancellation sums against 8 sqrt(n) eps64 sum|terms|, float32 results against float32
rounding of their magnitude, exact equality only where the result is exact by construction). The
helpers are imported as ``from _tolerance import ...`` (``pythonpath = ["tests"]`` in
pyproject.toml).

The header of every run names the kernel overrides in effect, so that a failure can be tied to the
machine code that produced it: OpenBLAS picks its kernels by CPU unless ``OPENBLAS_CORETYPE`` says
otherwise (Haswell, SkylakeX, Cooperlake, SapphireRapids, Zen, Prescott...), NumPy's ufuncs skip
the SIMD extensions listed in ``NPY_DISABLE_CPU_FEATURES`` (for example
``"X86_V4 AVX512_ICL AVX512_SPR"``), and Numba compiles for ``NUMBA_CPU_NAME`` (``generic``,
``haswell``, ...) instead of the host CPU. Setting them reproduces another machine's rounding here.
"""

from __future__ import annotations

import os


def pytest_report_header(config):
    settings = [
        f"{name}={os.environ[name]}"
        for name in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", "NUMBA_CPU_NAME")
        if name in os.environ
    ]
    return "kernel overrides: " + (", ".join(settings) or "none (the CPU's own OpenBLAS and SIMD paths)")
