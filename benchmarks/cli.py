"""Start-up time of the ``dermis`` command: whole processes, against ``python -c pass``.

Each row is the median wall time of ``--repeats`` fresh processes (after one warm-up run that fills
the Numba and bytecode caches), timed in the same run as the bare interpreter, so the ratio
column is comparable across machines. The CPU column (user + system time of the process,
median) is what the command costs when the machine is busy and wall time is inflated. Targets:
``dermis --help`` <= 0.2 s and a warm ``dermis bake preintegrated --size 256x256`` <= 0.5 s.

"Warm" is what an installed dermis sees from its second run on: Numba's cache filled and every
module's bytecode compiled. The commands run with their bytecode in a temporary folder
(``PYTHONPYCACHEPREFIX``) and with ``PYTHONDONTWRITEBYTECODE`` removed, so that a development
shell that sets it does not time the compilation of every module on every run.

Run: ``.venv/bin/python benchmarks/cli.py [--repeats 7]``.
"""

from __future__ import annotations

import argparse
import os
import resource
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


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _median_times(command: list[str], repeats: int, env: dict) -> tuple[float, float]:
    """Median wall and CPU seconds of ``command`` as a fresh process."""

    def once() -> tuple[float, float]:
        cpu, start = _children_cpu(), time.perf_counter()
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, env=env)
        return time.perf_counter() - start, _children_cpu() - cpu

    once()  # warm-up: caches filled, files in the page cache
    runs = [once() for _ in range(repeats)]
    return statistics.median(wall for wall, _ in runs), statistics.median(cpu for _, cpu in runs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="processes per row (median), >= 5")
    repeats = max(5, parser.parse_args().repeats)
    folder = Path(tempfile.mkdtemp(prefix="dermis-bench-cli-"))
    env = {name: value for name, value in os.environ.items() if name != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(folder / "bytecode")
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
        print(f"{'command':<54} {'median s':>9} {'x python':>9} {'cpu s':>7} {'target s':>9}  met")
        for label, target_key, command in rows:
            seconds, cpu = _median_times(command, repeats, env)
            baseline = seconds if baseline is None else baseline
            target = TARGETS.get(target_key)
            verdict = "" if target is None else ("yes" if seconds <= target else "NO")
            target_text = "" if target is None else f"{target:.2f}"
            print(f"{label:<54} {seconds:>9.3f} {seconds / baseline:>9.1f} {cpu:>7.3f} {target_text:>9}  {verdict}")
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
