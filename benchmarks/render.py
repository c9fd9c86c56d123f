"""Per-pass GPU times of the deferred skin pipeline, and the 256x256 frame budget per test scene.

Run: ``.venv/bin/python benchmarks/render.py [--runs N] [--width W --height H]``; the default
256x256 is what a software rasteriser manages; ``--width 1920 --height 1080`` is the GPU size.

Pass times come from GL_TIME_ELAPSED timer queries (moderngl ``ctx.query(time=True)``), the
median of N runs after one warm-up frame (which pays for shader compilation and LUT bakes). The
baseline is the ``lambert`` mode of the same scene, timed in the same run; every other
configuration is shown with its ratio to it, and each SSS pass with its ratio to Jimenez et al.'s
reference pass (SeparableSSS.h's 17-tap kernel with its follow-surface lerp, the pass ``ssss``
ran before it followed the surface). On a software rasteriser (Mesa llvmpipe) the numbers
are a relative profile only: which pass dominates, not what a GPU would take. The same script runs
on a machine with a GPU and no display (EGL). Nothing here is asserted; it prints.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from dermis.render import load_scene, render_scene
from dermis.render.context import is_software_renderer, renderer_name

PASSES = ("shadow", "gbuffer", "lighting", "indirect", "sss", "composite")


def _jimenez(scene):
    return load_scene(scene).with_settings(sss_kernel="jimenez2015", sss_taps=17)


#: (label, scene, keyword arguments); the first is the baseline, the second the reference SSS pass.
CONFIGURATIONS = (
    ("sphere lambert (baseline)", "sphere", {"mode": "lambert"}),
    ("sphere ssss jimenez2015 17 (SSS ref)", _jimenez("sphere"), {"mode": "ssss"}),
    ("sphere ue4_preintegrated", "sphere", {"mode": "ue4_preintegrated"}),
    ("sphere preintegrated", "sphere", {"mode": "preintegrated"}),
    ("sphere preintegrated_normal_blur", "sphere", {"mode": "preintegrated_normal_blur"}),
    ("sphere ssss (surface, 25 taps)", "sphere", {"mode": "ssss"}),
    ("sphere ssss_disk (64 samples)", "sphere", {"mode": "ssss_disk"}),
    ("ear preintegrated + translucency", "ear", {"mode": "preintegrated", "translucency": True}),
    ("ear ssss + translucency", "ear", {"mode": "ssss", "translucency": True}),
    ("ear ssss_disk + translucency", "ear", {"mode": "ssss_disk", "translucency": True}),
    ("probe-sphere lambert + skin-zh probe", "probe-sphere", {"mode": "lambert", "probe": "skin-zh"}),
)

#: The test scenes that must render at 256x256 in under a second on llvmpipe.
BUDGET_SCENES = (
    ("sphere", {"mode": "preintegrated"}),
    ("sphere", {"mode": "ssss"}),
    ("sphere", {"mode": "ssss_disk"}),
    ("ear", {"mode": "ssss", "translucency": True}),
    ("probe-sphere", {"mode": "lambert", "probe": "skin-zh"}),
)
CONSTANT_BUDGET_S = 1.0


def median_timings(scene, keywords, size, runs):
    render_scene(scene, size=size, **keywords)  # warm-up: compilation, bakes, target allocation
    samples = [render_scene(scene, size=size, **keywords).timings for _ in range(runs)]
    table = {}
    for name in (*PASSES, "total_cpu_ms"):
        values = [t[name] for t in samples if name in t and np.isfinite(t[name])]
        table[name] = statistics.median(values) if values else None
    return table


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--width", type=int, default=256)
    parser.add_argument("--height", type=int, default=256)
    args = parser.parse_args(argv)
    size = (args.width, args.height)

    print(f"renderer: {renderer_name()}")
    if is_software_renderer():
        print("software rasteriser: these times are a RELATIVE profile only (which pass costs most), not GPU times")
    print(
        f"{args.width}x{args.height}, median of {args.runs} runs after 1 warm-up, GPU ms per pass (GL_TIME_ELAPSED)\n"
    )

    header = (
        f"{'configuration':40s}"
        + "".join(f"{p:>10s}" for p in PASSES)
        + f"{'sum GPU':>10s}{'wall':>10s}{'x base':>8s}{'sss x ref':>10s}"
    )
    print(header)
    print("-" * len(header))
    baseline = reference_sss = None
    for label, scene, keywords in CONFIGURATIONS:
        table = median_timings(scene, keywords, size, args.runs)
        gpu = sum(v for k, v in table.items() if k in PASSES and v is not None)
        baseline = baseline or gpu
        cells = "".join(f"{table[p]:10.2f}" if table[p] is not None else f"{'-':>10s}" for p in PASSES)
        sss = table["sss"] if keywords["mode"].startswith("ssss") else None
        if sss is not None and reference_sss is None:
            reference_sss = sss
        ratio = f"{sss / reference_sss:10.2f}" if sss is not None and reference_sss else f"{'-':>10s}"
        print(f"{label:40s}{cells}{gpu:10.2f}{table['total_cpu_ms']:10.1f}{gpu / baseline:8.2f}{ratio}")
        sys.stdout.flush()

    print(f"\nframe budget: every test scene at 256x256 in under {CONSTANT_BUDGET_S:g} s (wall, median of {args.runs})")
    print(f"{'scene':44s}{'wall ms':>10s}{'budget':>10s}")
    for scene, keywords in BUDGET_SCENES:
        render_scene(scene, size=256, **keywords)
        walls = []
        for _ in range(args.runs):
            started = time.perf_counter()
            render_scene(scene, size=256, **keywords)
            walls.append(time.perf_counter() - started)
        wall = statistics.median(walls)
        label = f"{scene} " + " ".join(f"{k}={v}" for k, v in keywords.items())
        print(f"{label:44s}{wall * 1e3:10.1f}{'met' if wall < CONSTANT_BUDGET_S else 'MISSED':>10s}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
