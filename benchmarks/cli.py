"""Start-up time of the ``dermis`` command: whole processes, against ``python -c pass``.

Each row is the median wall time of ``--repeats`` fresh processes (after one warm-up run that fills
the Numba and bytecode caches), timed in the same run as the bare interpreter, so the ratio
column is comparable across machines. Targets: ``dermis --help`` <= 0.2 s and a warm
``dermis bake preintegrated --size 256x256`` <= 0.5 s.

Run: ``.venv/bin/python benchmarks/cli.py [--repeats 7]``.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: Target wall time (s) of each command, or None for the baseline.
TARGETS = {"help": 0.2, "bake": 0.5}


def _dermis() -> list[str]:
    """The installed console script next to this interpreter, else the module entry point."""
    script = Path(sys.executable).with_name("dermis")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-m", "dermis.cli.main"]


def _median_wall(command: list[str], repeats: int) -> float:
    def once() -> float:
        start = time.perf_counter()
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        return time.perf_counter() - start

    once()  # warm-up: caches filled, files in the page cache
    return statistics.median(once() for _ in range(repeats))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="processes per row (median), >= 5")
    repeats = max(5, parser.parse_args().repeats)
    folder = Path(tempfile.mkdtemp(prefix="dermis-bench-cli-"))
    try:
        rows = [
            ("python -c pass", None, [sys.executable, "-c", "pass"]),
            ("dermis --help", "help", [*_dermis(), "--help"]),
            ("dermis bake --help", None, [*_dermis(), "bake", "--help"]),
            ("dermis profile list", None, [*_dermis(), "profile", "list"]),
            (
                "dermis bake preintegrated --size 256x256 -o lut.exr",
                "bake",
                [*_dermis(), "bake", "preintegrated", "--size", "256x256", "-o", str(folder / "lut.exr")],
            ),
        ]
        baseline = None
        print(f"whole-process wall time, median of {repeats} runs after one warm-up ({sys.platform})")
        print(f"{'command':<54} {'median s':>9} {'x python':>9} {'target s':>9}  met")
        for label, target_key, command in rows:
            seconds = _median_wall(command, repeats)
            baseline = seconds if baseline is None else baseline
            target = TARGETS.get(target_key)
            verdict = "" if target is None else ("yes" if seconds <= target else "NO")
            target_text = "" if target is None else f"{target:.2f}"
            print(f"{label:<54} {seconds:>9.3f} {seconds / baseline:>9.1f} {target_text:>9}  {verdict}")
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
