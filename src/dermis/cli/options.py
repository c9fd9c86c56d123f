"""Parsers for option values that several command groups share (sizes, number triples).

Each turns the text a user typed into numbers or raises a :class:`DermisError` that names the
option and shows the expected form.
"""

from __future__ import annotations

import re

from dermis.errors import DermisError
from dermis.validation import CONSTANT_MAXIMUM_TEXTURE_SIZE

_SIZE = re.compile(r"^\s*(\d+)\s*(?:[xX]\s*(\d+)\s*)?$")


def parse_size(text: str, unit: str = "texels", maximum: int = CONSTANT_MAXIMUM_TEXTURE_SIZE) -> tuple[int, int]:
    """``"WxH"`` (or ``"N"`` for N x N) as (width, height), each in 1..``maximum``."""
    match = _SIZE.match(text)
    if match is None:
        raise DermisError(f"--size must look like 256x256 or 256 (width x height in {unit}), got {text!r}")
    width = int(match.group(1))
    height = int(match.group(2)) if match.group(2) is not None else width
    for value, what in ((width, "width"), (height, "height")):
        if not 1 <= value <= maximum:
            raise DermisError(f"--size {what} must be between 1 and {maximum} {unit}, got {value}")
    return width, height


def parse_triple(text: str, what: str, broadcast: bool = False) -> tuple[float, float, float]:
    """``"0.48,0.41,0.28"`` as three floats; with ``broadcast``, one number stands for all three."""
    parts = [part for part in re.split(r"[,\s]+", text.strip()) if part]
    try:
        values = [float(part) for part in parts]
    except ValueError:
        raise DermisError(f"{what} must be three numbers like 0.48,0.41,0.28, got {text!r}") from None
    if broadcast and len(values) == 1:
        values = values * 3
    if len(values) != 3:
        expected = "one number or three (R,G,B)" if broadcast else "three numbers separated by commas"
        raise DermisError(f"{what} must be {expected}, got {text!r}")
    return tuple(values)
