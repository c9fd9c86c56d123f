"""What writing a texture and its sidecar as one unit costs, against plain writes of the same bytes.

Baseline: the texture's and the sidecar's bytes written with ``open(path, "wb").write`` (no
temporary file, no fsync, no lock: what a non-atomic writer does). Also shown: the same two files
written atomically one after the other (temporary file, fsync, rename each), the scheme dermis
used before pairs became one unit. Encoding is done once, outside the timings, so the rows
compare only the file handling. Medians of 21 runs on the folder given (default: a temporary one).

Run: ``.venv/bin/python benchmarks/io.py [folder]``.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from _timing import median_seconds
from dermis.io import write_texture
from dermis.io.atomic import atomic_write_bytes, atomic_write_group
from dermis.io.sidecar import sidecar_path


def _plain(path: Path, data: bytes) -> None:
    with open(path, "wb") as stream:
        stream.write(data)


def main(folder: Path) -> None:
    rows = []
    for size in (64, 256, 1024):
        lut = np.random.default_rng(size).random((size, size, 3)).astype(np.float32)
        target = folder / f"lut{size}.exr"
        write_texture(target, lut)  # the bytes the writers below handle
        data, text = target.read_bytes(), sidecar_path(target).read_bytes()
        side = sidecar_path(target)

        def plain(target=target, side=side, data=data, text=text):
            _plain(target, data)
            _plain(side, text)

        def two_atomic(target=target, side=side, data=data, text=text):
            atomic_write_bytes(target, data)
            atomic_write_bytes(side, text)

        def one_unit(target=target, side=side, data=data, text=text):
            atomic_write_group([(side, text), (target, data)])

        timings = [median_seconds(write, repeats=21) for write in (plain, two_atomic, one_unit)]
        rows.append((size, len(data), *timings))
    print(f"{'LUT':>10} {'bytes':>9} {'plain ms':>9} {'2 atomic ms':>12} {'1 unit ms':>10} {'unit/plain':>11}")
    for size, count, plain_s, two_s, unit_s in rows:
        print(
            f"{size:>4} x {size:<4}{count:>9} {plain_s * 1e3:>9.3f} {two_s * 1e3:>12.3f} {unit_s * 1e3:>10.3f} "
            f"{unit_s / plain_s:>11.1f}"
        )


if __name__ == "__main__":
    if len(sys.argv) > 1:
        main(Path(sys.argv[1]))
    else:
        with tempfile.TemporaryDirectory() as temporary:
            main(Path(temporary))
