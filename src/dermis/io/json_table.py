"""Texture data as a JSON table: the sidecar's description followed by the numbers.

For tools without an image loader (web pages, spreadsheets, tests in other languages). The object
holds every sidecar key (shape, axes, encoding, channels, profile, ...) and ``"data"``, nested as
``data[row][col][channel]``, one texel row per line. Numbers are the shortest decimals that read
back as the same float32, so ``numpy.float32(json.loads(text)["data"])`` is exactly the data.
"""

from __future__ import annotations

import json

import numpy as np

from dermis.errors import DermisError
from dermis.io.float_text import float32_json_list

#: The key that holds the numbers; metadata may not use it.
DATA_KEY = "data"


def encode_json_table(image: np.ndarray, description: dict) -> str:
    """JSON text of ``image`` with its sidecar ``description``.

    Parameters
    ----------
    image : ndarray, shape (H, W, C), float32
    description : dict
        A sidecar (see :func:`dermis.io.sidecar.build_sidecar`); must not contain ``"data"``.

    Returns
    -------
    str
        Deterministic text: description keys sorted, ``"data"`` last, final newline.
    """
    if DATA_KEY in description:
        raise DermisError(f"metadata key {DATA_KEY!r} is where a JSON table keeps its numbers; rename it")
    head = json.dumps(description, indent=2, sort_keys=True, allow_nan=False, ensure_ascii=False)
    channels = image.shape[2]
    rows = []
    for row in image:
        flat = float32_json_list(row)
        texels = [flat[start : start + channels] for start in range(0, len(flat), channels)]
        rows.append("    " + json.dumps(texels, allow_nan=False))
    body = ",\n".join(rows)
    # Indented json.dumps of a non-empty dict ends in "\n}": open it up and append the data.
    prefix = f"{head[:-2]},\n" if description else "{\n"
    return f'{prefix}  "{DATA_KEY}": [\n{body}\n  ]\n}}\n'


def decode_json_table(text: str, source: str = "JSON table") -> tuple[np.ndarray, dict]:
    """The data and description of a JSON table written by :func:`encode_json_table`.

    Parameters
    ----------
    text : str
    source : str
        What the text is, for messages.

    Returns
    -------
    image : ndarray, shape (H, W, C), float32
    description : dict
        Everything but ``"data"``.

    Raises
    ------
    DermisError
        If the text is not such a table (no ``"data"``, ragged rows, or a shape that disagrees).
    """
    from dermis.io.reading import parse_json

    table = parse_json(text, source)
    if not isinstance(table, dict) or DATA_KEY not in table:
        raise DermisError(f"JSON table has no {DATA_KEY!r} entry")
    try:
        image = np.asarray(table.pop(DATA_KEY), dtype=np.float32)
    except (TypeError, ValueError):
        raise DermisError("JSON table data is ragged or not numeric") from None
    shape = table.get("shape")
    if image.ndim != 3 or (
        isinstance(shape, dict)
        and [shape.get("height"), shape.get("width"), shape.get("channels")] != list(image.shape)
    ):
        raise DermisError(f"JSON table data has shape {image.shape}, which its 'shape' entry contradicts")
    return image, table
