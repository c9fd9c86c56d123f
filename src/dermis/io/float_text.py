"""Decimal text for float32 values: the shortest string that reads back as the same float32.

Shader snippets, JSON tables and sidecars all print numbers through this module, so a value has
one spelling everywhere and parsing it (a GLSL or HLSL compiler, ``json.loads`` followed by a cast
to float32) gives back the exact float32 that dermis computed. The digits come from NumPy's
Dragon4 in ``unique`` mode (shortest output that rounds back to the same value); binary32 never
needs more than 9 significant digits.

References
----------
Steele, White (1990), "How to Print Floating-Point Numbers Accurately", PLDI '90 (Dragon4).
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
    """A Python float that prints (``repr``, ``json.dumps``) as the shortest float32 decimal.

    Converting the shortest decimal to a Python float keeps its digits, so
    ``numpy.float32(json.loads(json.dumps(x)))`` gives the float32 back exactly. (``str`` of a
    NumPy scalar is not used: it depends on ``numpy.set_printoptions``, which colour-science sets
    to ``legacy="1.13"`` on import, and then prints only 6 digits.)
    """
    return float(float32_text(value))


def float32_json_list(values) -> list[float]:
    """:func:`float32_json` of every element of ``values`` (any shape), flattened, in C order."""
    return [float32_json(single) for single in np.asarray(values, dtype=np.float32).ravel()]
