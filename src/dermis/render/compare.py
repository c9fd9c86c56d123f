"""Side-by-side comparison sheets: one scene rendered in several modes, each frame labelled.

The sheet is the display frames in a row with a caption strip under each, drawn with Pillow's
bundled font (deterministic for a given Pillow version), on a dark grey background.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dermis.errors import DermisError

#: Caption strip height and gap between frames, pixels; background grey (sRGB 8-bit).
CONSTANT_CAPTION_HEIGHT = 22
CONSTANT_GAP = 4
CONSTANT_SHEET_GREY = 40


@dataclass
class ComparisonSheet:
    """A comparison sheet.

    Attributes
    ----------
    image : ndarray, shape (H, W, 3), uint8
        The labelled sheet (sRGB).
    results : dict
        Mode -> :class:`~dermis.render.RenderResult`, in sheet order.
    """

    image: np.ndarray
    results: dict


def parse_modes(modes) -> list[str]:
    """Modes from a list or a comma-separated string, checked, duplicates refused."""
    from dermis.render.pipeline import MODES

    if isinstance(modes, str):
        modes = [m.strip() for m in modes.split(",") if m.strip()]
    modes = list(modes)
    if not modes:
        raise DermisError(f"give at least one mode, from {', '.join(MODES)}")
    for mode in modes:
        if mode not in MODES:
            raise DermisError(f"unknown mode {mode!r}; use one of {', '.join(MODES)}")
    if len(set(modes)) != len(modes):
        raise DermisError("each mode may appear only once on a sheet")
    return modes


def label_strip(text: str, width: int, height: int = CONSTANT_CAPTION_HEIGHT) -> np.ndarray:
    """A (height, width, 3) uint8 caption with ``text`` centred in white, shrunk to fit."""
    from PIL import Image, ImageDraw, ImageFont

    strip = Image.new("RGB", (width, height), (CONSTANT_SHEET_GREY,) * 3)
    draw = ImageDraw.Draw(strip)
    size = max(6, height - 8)
    while True:
        font = ImageFont.load_default(size=size)
        left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
        if right - left <= width - 4 or size <= 6:
            break
        size -= 1
    draw.text(
        ((width - (right - left)) / 2 - left, (height - (bottom - top)) / 2 - top),
        text,
        fill=(235, 235, 235),
        font=font,
    )
    return np.asarray(strip, dtype=np.uint8)


def assemble_sheet(frames: list[np.ndarray], labels: list[str]) -> np.ndarray:
    """Frames (each (H, W, 3) uint8, same size) side by side with a caption under each."""
    height, width, _ = frames[0].shape
    columns = []
    for frame, label in zip(frames, labels, strict=True):
        columns.append(np.concatenate([frame, label_strip(label, width)], axis=0))
    gap = np.full((height + CONSTANT_CAPTION_HEIGHT, CONSTANT_GAP, 3), CONSTANT_SHEET_GREY, np.uint8)
    pieces = []
    for index, column in enumerate(columns):
        if index:
            pieces.append(gap)
        pieces.append(column)
    return np.concatenate(pieces, axis=1)


def compare(
    scene="sphere",
    modes=("lambert", "preintegrated", "ssss"),
    translucency: bool | None = None,
    probe: str | None = None,
    size=192,
    profile="dEon2007",
    lut_geometry: str = "ring",
) -> ComparisonSheet:
    """Render ``scene`` once per mode and lay the frames out side by side, labelled.

    Parameters
    ----------
    scene, translucency, probe, size, profile, lut_geometry
        As in :func:`dermis.render.render_scene` (shared by every frame).
    modes : sequence of str or str
        Modes in sheet order, e.g. ``"lambert,preintegrated,ssss"``.

    Returns
    -------
    ComparisonSheet
    """
    from dermis.render.pipeline import render_scene
    from dermis.render.scene import load_scene

    modes = parse_modes(modes)
    loaded = load_scene(scene)
    results = {
        mode: render_scene(
            loaded,
            mode=mode,
            translucency=translucency,
            probe=probe,
            size=size,
            profile=profile,
            lut_geometry=lut_geometry,
        )
        for mode in modes
    }
    return ComparisonSheet(assemble_sheet([r.display for r in results.values()], modes), results)


def write_sheet(sheet, path) -> Path:
    """Write a sheet (a :class:`ComparisonSheet` or an (H, W, 3) uint8 array) as PNG."""
    from dermis.io.atomic import atomic_write_bytes, is_stream
    from dermis.render.output import png_bytes

    path = Path(path)
    if path.suffix.lower() != ".png" and not is_stream(path):  # a pipe or terminal takes the PNG
        raise DermisError(f"comparison sheets are PNG files; use a .png name, not {path.name}")
    image = sheet.image if isinstance(sheet, ComparisonSheet) else sheet
    return atomic_write_bytes(path, png_bytes(image))
