"""Decimal text for float32 values: the shortest string that reads back as the same float32.

Shader snippets, JSON tables and sidecars all print numbers through this module, so a value has
one spelling everywhere and parsing it (a GLSL or HLSL compiler, ``json.loads`` followed by a cast
to float32) gives back the exact float32 that dermis computed. The shortest round-trip digits are
Steele and White's / Burger and Dybvig's criterion as implemented by NumPy's Dragon4
(``unique=True``); at most 9 significant digits are ever needed for binary32.
"""

from __future__ import annotations

import numpy as np

# Outside this magnitude range positional notation gets long; switch to an exponent.
_POSITIONAL_MIN = 1e-4
_POSITIONAL_MAX = 1e7


def float32_text(value) -> str:
    """Shortest decimal text that parses back to ``float32(value)``; always has '.' or 'e'.

    Parameters
    ----------
    value : float
        Rounded to the nearest float32 first (round half to even).

    Returns
    -------
    str
        For example ``"1.0"``, ``"0.1"``, ``"-2.5e-06"``. Valid as a GLSL, HLSL, C and JSON
        number.
    """
    single = np.float32(value)
    magnitude = abs(float(single))
    if magnitude == 0.0 or _POSITIONAL_MIN <= magnitude < _POSITIONAL_MAX:
        text = np.format_float_positional(single, unique=True, trim="0")
    else:
        text = np.format_float_scientific(single, unique=True, trim="0", exp_digits=2)
    return text


def float32_json(value) -> float:
    """A Python float whose ``repr`` is :func:`float32_text` of ``value`` (for ``json.dumps``)."""
    return float(float32_text(value))
