"""Timing shared by the benchmark scripts: the median of several runs after one warm-up run.

Machines are shared and noisy, so every script reports medians (and ratios against a baseline timed
in the same run), never a single run.
"""

from __future__ import annotations

import statistics
import time


def median_seconds(function, repeats: int = 5) -> float:
    """Median wall time of ``function()`` in seconds over ``repeats`` runs, after one warm-up run.

    The warm-up absorbs first-call costs (imports, Numba compilation, caches) that an interactive
    user pays once.
    """
    function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def command_seconds(argv, runs: int) -> float:
    """Median wall time of the command ``argv`` in seconds over ``runs`` fresh processes (no warm-up:
    a fresh process is what a user waits for)."""
    import subprocess

    walls = []
    for _ in range(runs):
        started = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        walls.append(time.perf_counter() - started)
    return statistics.median(walls)
