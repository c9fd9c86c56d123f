"""The scanned head: ``dermis render head`` and ``dermis compare head`` as whole commands, and each
pass of one frame.

Run: ``.venv/bin/python benchmarks/head.py [--runs N] [--size N]``.

Table 1 times whole commands in fresh processes (imports, GL context, shader compilation, the
head's maps and LUT bakes, the frames and the PNG), median of N, against the issue's targets
(render 512 x 512 <= 5 s, compare of every mode <= 10 s on llvmpipe); the baseline is
``dermis render sphere --mode lambert`` timed in the same run. Table 2 is the median GPU time of
each pass per mode in one process after a warm-up frame (a relative profile on a software
rasteriser). Nothing here is asserted; it prints.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

import numpy as np

from _timing import command_seconds
from dermis.render import render_scene
from dermis.render.context import renderer_name
from dermis.render.pipeline import MODES

PASSES = ("shadow", "gbuffer", "lighting", "indirect", "sss", "composite")
DERMIS = Path(sys.executable).with_name("dermis")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--size", type=int, default=512)
    args = parser.parse_args(argv)
    size = str(args.size)
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        rows = [
            ("render sphere --mode lambert (baseline)", [DERMIS, "render", "sphere", "--mode", "lambert"], None),
            ("render head (preintegrated)", [DERMIS, "render", "head"], 5.0),
            ("render head-backlit (translucency)", [DERMIS, "render", "head-backlit"], 5.0),
            ("compare head, every mode", [DERMIS, "compare", "head", "--modes", ",".join(MODES)], 10.0),
        ]
        print(f"renderer: {renderer_name()}; {args.size} x {args.size}; median of {args.runs} fresh processes\n")
        print("| command | s | x baseline | target s |\n|---|---|---|---|")
        baseline = None
        for label, command, target in rows:
            argv_ = [str(a) for a in command] + ["--size", size, "-o", str(out / "frame.png")]
            seconds = command_seconds(argv_, args.runs)
            baseline = baseline or seconds
            print(f"| {label} | {seconds:.2f} | {seconds / baseline:.2f} | {target or ''} |")
    print(f"\n| mode | {' | '.join(PASSES)} | total CPU ms |\n|---|{'---|' * (len(PASSES) + 1)}")
    for mode in MODES:
        render_scene("head", mode=mode, size=args.size)
        samples = [render_scene("head", mode=mode, size=args.size).timings for _ in range(args.runs)]
        cells = []
        for name in (*PASSES, "total_cpu_ms"):
            values = [t[name] for t in samples if np.isfinite(t.get(name, np.nan))]
            cells.append(f"{statistics.median(values):.1f}" if values else "-")
        print(f"| {mode} | {' | '.join(cells)} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
