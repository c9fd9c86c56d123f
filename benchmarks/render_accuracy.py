"""Accuracy of every renderer mode on the built-in sphere scene, against the exact answer.

Run: ``.venv/bin/python benchmarks/render_accuracy.py [--size N]``.

The ``sphere`` scene (radius 5 mm, d'Eon 2007, one directional light) rendered with specular off,
its linear frame compared pixel by pixel with albedo x light x D(N . L), D the sphere's surface
integral of the profile (:mod:`dermis.render.accuracy`). Columns: RMSE (linear radiance), RMSE as
a fraction of Lambert's (the baseline, rendered in the same run), and the red/green ratio in
Lambert's 2-20 % luminance band as a multiple of Lambert's, each beside its target (issue 9):
``ssss`` <= 0.5, the best screen-space mode (``ssss``, ``ssss_disk``) <= 0.3, ``preintegrated``
with the sphere LUT <= 0.1; red ratio >= 1.05 for ``preintegrated`` and ``ssss``; "met" says
whether the row meets it. Nothing is asserted here; tests/render/test_accuracy.py asserts, at a
small size, the targets that are met.
"""

from __future__ import annotations

import argparse
import time

from dermis.render import MODES
from dermis.render.accuracy import sphere_frame_errors


def rows():
    """Every mode, plus the sphere LUT and Jimenez's reference kernel and follow-surface lerp."""
    entries = [mode for mode in MODES if mode != "lambert"]
    entries.append(("preintegrated (sphere LUT)", "preintegrated", {"lut_geometry": "sphere"}))
    entries.append(
        (
            "ssss (jimenez2015 kernel)",
            "ssss",
            {"scene": lambda s: s.with_settings(sss_kernel="jimenez2015", sss_taps=17)},
        )
    )
    entries.append(
        (
            "ssss (jimenez2015, follow 0)",
            "ssss",
            {"scene": lambda s: s.with_settings(sss_kernel="jimenez2015", sss_taps=17, follow_surface=0.0)},
        )
    )
    return entries


#: Row label -> largest RMSE as a fraction of Lambert's (issue 9); the screen-space modes share 0.3.
RMSE_TARGETS = {"ssss": 0.3, "ssss_disk": 0.3, "preintegrated (sphere LUT)": 0.1}
#: Row label -> smallest red ratio as a multiple of Lambert's.
RED_TARGETS = {"preintegrated": 1.05, "ssss": 1.05}


def _target(value: float, target: float | None, most: bool) -> str:
    if target is None:
        return f"{'':>10s}{'':>6s}"
    met = value <= target if most else value >= target
    return f"{('<= ' if most else '>= ') + format(target, '.2f'):>10s}{'yes' if met else 'no':>6s}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=192)
    args = parser.parse_args(argv)
    started = time.perf_counter()
    errors = sphere_frame_errors(rows(), size=args.size)
    lambert = errors["lambert"]
    print(f"sphere scene, {args.size}x{args.size}, specular 0, d'Eon 2007\n")
    header = (
        f"{'mode':32s}{'RMSE':>12s}{'x Lambert':>12s}{'target':>10s}{'met':>6s}"
        f"{'red/green':>12s}{'x Lambert':>12s}{'target':>10s}{'met':>6s}"
    )
    print(header)
    print("-" * len(header))
    for label, error in errors.items():
        fraction, red = error.rmse / lambert.rmse, error.red_ratio / lambert.red_ratio
        print(
            f"{label:32s}{error.rmse:12.5f}{fraction:12.3f}{_target(fraction, RMSE_TARGETS.get(label), True)}"
            f"{error.red_ratio:12.3f}{red:12.3f}{_target(red, RED_TARGETS.get(label), False)}"
        )
    print("\nssss <= 0.5 x Lambert: " + ("met" if errors["ssss"].rmse <= 0.5 * lambert.rmse else "not met"))
    print(f"\n{time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
