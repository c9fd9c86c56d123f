"""Parsers and option types that several command groups share (sizes, number triples, choices).

Each parser turns the text a user typed into numbers or raises a :class:`DermisError` that names
the option and shows the expected form. Nothing here imports NumPy or a baker: option
declarations are built when ``dermis --help`` lists the commands, so whatever they need from a
heavy module is looked up only when the option is parsed or its command's help is shown.
"""

from __future__ import annotations

import math
import re
from importlib import import_module

import click

from dermis.errors import DermisError

#: Largest texture side the bakers accept, texels (:data:`dermis.validation.CONSTANT_MAXIMUM_TEXTURE_SIZE`,
#: written out here for the help texts; a test keeps the two equal).
TEXTURE_SIZE_LIMIT = 8192

_SIZE = re.compile(r"^ *([0-9]+) *(?:[xX] *([0-9]+) *)?$")


class LazyChoice(click.Choice):
    """A :class:`click.Choice` whose choices are a sequence in a module imported on first use.

    Parameters
    ----------
    source : str
        ``"module:attribute"`` of the sequence (e.g. ``"dermis.bake.preintegrated:GEOMETRIES"``).
    convert : callable, optional
        Applied to every element (e.g. ``str`` for numbers).
    """

    def __init__(self, source: str, convert=None, case_sensitive: bool = True):
        self._source = source
        self._convert = convert
        self._choices: tuple | None = None
        self.case_sensitive = case_sensitive

    @property
    def choices(self) -> tuple:
        if self._choices is None:
            module_name, _, attribute = self._source.partition(":")
            values = getattr(import_module(module_name), attribute)
            self._choices = tuple(values if self._convert is None else map(self._convert, values))
        return self._choices

    @choices.setter
    def choices(self, values) -> None:
        self._choices = tuple(values)


def parse_size(text: str, unit: str = "texels", maximum: int | None = None) -> tuple[int, int]:
    """``"WxH"`` (or ``"N"`` for N x N) as (width, height), each in 1..``maximum``.

    ``maximum`` defaults to the bakers' limit, :data:`TEXTURE_SIZE_LIMIT`.
    """
    if maximum is None:
        maximum = TEXTURE_SIZE_LIMIT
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
    return values[0], values[1], values[2]


class _LazyRangeMixin:
    """Bounds of a click number range read on first use from a ``module:attribute``.

    The attribute is a :class:`dermis.validation.Range` (low, high, open ends; an infinite high
    end means unbounded) or, for integers, the upper bound itself. Values that are not finite
    (``nan``, ``inf``) are refused even when the range is unbounded.
    """

    def _setup(self, source: str, low=None) -> None:
        self._source = source
        self._low = low
        self._bounds: tuple | None = None
        self.clamp = False

    def _resolve(self) -> tuple:
        if self._bounds is None:
            module_name, _, attribute = self._source.partition(":")
            bound = getattr(import_module(module_name), attribute)
            if hasattr(bound, "low"):
                high = None if math.isinf(bound.high) else bound.high
                self._bounds = (bound.low, high, bound.low_open, bound.high_open)
            else:
                self._bounds = (self._low, bound, False, False)
        return self._bounds

    min = property(lambda self: self._resolve()[0], lambda self, value: None)
    max = property(lambda self: self._resolve()[1], lambda self, value: None)
    min_open = property(lambda self: self._resolve()[2], lambda self, value: None)
    max_open = property(lambda self: self._resolve()[3], lambda self, value: None)

    def convert(self, value, param, ctx):
        # A number is typed in ASCII on one line: float() would also take "\uff11" or "0.5\n".
        if isinstance(value, str) and (not value.isascii() or not value.isprintable()):
            self.fail(f"{value!r} is not a number written in ASCII digits.", param, ctx)
        number = super().convert(value, param, ctx)
        if isinstance(number, float) and not math.isfinite(number):
            self.fail(f"{number} is not a finite number.", param, ctx)
        return number


class LazyFloatRange(_LazyRangeMixin, click.FloatRange):
    """A :class:`click.FloatRange` whose bounds are a :class:`dermis.validation.Range` in ``source``."""

    def __init__(self, source: str):
        self._setup(source)


class LazyIntRange(_LazyRangeMixin, click.IntRange):
    """A :class:`click.IntRange` from ``low`` to the integer constant (or Range) in ``source``."""

    def __init__(self, low: int, source: str):
        self._setup(source, low)
