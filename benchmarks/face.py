"""The built-in face scene: ``dermis render face`` per mode, and what soft shadows and Penner's
penumbra cost in the lighting pass.

Run: ``.venv/bin/python benchmarks/face.py [--runs N] [--size N]``.

Table 1 times whole commands (``dermis render face --mode M``, a fresh process each: imports, GL
context, shader compilation, LUT bakes, the frame and the PNG), median of N; the baseline is
``dermis render sphere --mode lambert`` timed in the same run. Table 2 is the median GPU time of
each pass after a warm-up frame, in one process, for the pre-integrated mode with the key light's
shadow hard (radius 0, the baseline), soft (the scene's 15 mm lamp) and soft with the penumbra
LUT. On a software rasteriser (Mesa llvmpipe) the pass times are a relative profile only. Nothing
here is asserted; it prints.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import tempfile
from pathlib import Path

import numpy as np

from _timing import command_seconds
from dermis.render import render_scene
from dermis.render.context import is_software_renderer, renderer_name
from dermis.render.pipeline import MODES
from dermis.render.scene import load_scene

PASSES = ("shadow", "gbuffer", "lighting", "indirect", "sss", "composite")
DERMIS = Path(sys.executable).with_name("dermis")


def pass_times(scene, mode: str, size: int, runs: int) -> dict:
    render_scene(scene, mode=mode, size=size, probe="skin-zh")
    samples = [render_scene(scene, mode=mode, size=size, probe="skin-zh").timings for _ in range(runs)]
    return {
        name: statistics.median([t[name] for t in samples if np.isfinite(t.get(name, np.nan))] or [np.nan])
        for name in (*PASSES, "total_cpu_ms")
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--size", type=int, default=256)
    args = parser.parse_args(argv)
    size = str(args.size)
    print(f"renderer: {renderer_name()}")
    if is_software_renderer():
        print("software rasteriser: pass times are a RELATIVE profile only")

    print(f"\n1. whole commands at {size}x{size}, wall seconds, median of {args.runs} (fresh process each)")
    print(f"{'command':70s}{'wall s':>8s}{'x base':>8s}")
    with tempfile.TemporaryDirectory() as folder:
        output = str(Path(folder) / "frame.png")
        baseline = command_seconds(
            [str(DERMIS), "render", "sphere", "--mode", "lambert", "--size", size, "-o", output], args.runs
        )
        print(f"{'dermis render sphere --mode lambert (baseline)':70s}{baseline:8.2f}{1.0:8.2f}")
        for mode in MODES:
            argv = [str(DERMIS), "render", "face", "--mode", mode, "--size", size, "--probe", "skin-zh", "-o", output]
            wall = command_seconds(argv, args.runs)
            print(f"{'dermis render face --mode ' + mode + ' --probe skin-zh':70s}{wall:8.2f}{wall / baseline:8.2f}")
            sys.stdout.flush()
        argv = [str(DERMIS), "compare", "face", "--modes", ",".join(MODES), "--size", size, "-o", output]
        wall = command_seconds(argv, args.runs)
        print(f"{'dermis compare face --modes <all ' + str(len(MODES)) + '>':70s}{wall:8.2f}{wall / baseline:8.2f}")

    face = load_scene("face")
    key = face.lights[0]
    hard = dataclasses.replace(face, lights=(dataclasses.replace(key, radius=0.0), *face.lights[1:]))
    configurations = (
        ("hard shadow (radius 0), no penumbra (baseline)", hard.with_settings(penumbra=False)),
        ("soft shadow (radius 15 mm), no penumbra", face.with_settings(penumbra=False)),
        ("soft shadow + Penner's penumbra", face),
    )
    print(f"\n2. face, preintegrated, {size}x{size}: GPU ms per pass, median of {args.runs} after 1 warm-up")
    header = f"{'configuration':50s}" + "".join(f"{p:>10s}" for p in PASSES) + f"{'sum':>9s}{'x base':>8s}"
    print(header)
    print("-" * len(header))
    base = None
    for label, scene in configurations:
        table = pass_times(scene, "preintegrated", args.size, args.runs)
        total = sum(table[p] for p in PASSES if np.isfinite(table[p]))
        base = base or total
        cells = "".join(f"{table[p]:10.2f}" for p in PASSES)
        print(f"{label:50s}{cells}{total:9.1f}{total / base:8.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
