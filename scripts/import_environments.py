"""Rebuild ``src/dermis/data/environments/*.exr`` from the npm package ``@pmndrs/assets``.

Run once by a maintainer (not at install or run time):

    npm pack @pmndrs/assets@1.7.0 && tar xzf pmndrs-assets-1.7.0.tgz
    .venv/bin/python scripts/import_environments.py package/hdri

Each ``<name>.exr.js`` holds a base64 data URL of a DWAB-compressed EXR; its negative texels (the
lossy codec's ringing around bright lights) are clamped to 0 and the image is written again with
dermis's own EXR writer (half floats, ZIP), atomically.
"""

from __future__ import annotations

import base64
import sys
import tempfile
from pathlib import Path

import numpy as np
import OpenEXR

from dermis.io.atomic import atomic_write_bytes
from dermis.io.exr import encode_exr

NAMES = ("studio", "city", "apartment")
TARGET = Path(__file__).resolve().parent.parent / "src" / "dermis" / "data" / "environments"


def decode(module: Path) -> np.ndarray:
    """The (H, W, 3) float32 radiance of one ``<name>.exr.js`` module."""
    text = module.read_text(encoding="utf-8")
    data = base64.b64decode(text.split("base64,", 1)[1].rsplit("'", 1)[0])
    with tempfile.NamedTemporaryFile(suffix=".exr") as file:
        file.write(data)
        file.flush()
        with OpenEXR.File(file.name) as exr:
            return np.asarray(exr.channels()["RGB"].pixels, dtype=np.float32)


def main(folder: str) -> None:
    for name in NAMES:
        radiance = np.maximum(decode(Path(folder) / f"{name}.exr.js"), 0.0)
        atomic_write_bytes(TARGET / f"{name}.exr", encode_exr(radiance, "half"))
        print(f"{name}: {radiance.shape[1]} x {radiance.shape[0]}, mean {radiance.mean(axis=(0, 1)).round(3)}")


if __name__ == "__main__":
    main(sys.argv[1])
