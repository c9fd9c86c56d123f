"""Run ``dermis`` as a separate process, as a user would (shared by the tests in tests/cli)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

#: The console script installed next to the test interpreter.
DERMIS = Path(sys.executable).with_name("dermis")


def dermis_command(*argv) -> list[str]:
    if DERMIS.exists():
        return [str(DERMIS), *map(str, argv)]
    return [sys.executable, "-m", "dermis.cli.main", *map(str, argv)]


def environment(**changes) -> dict:
    """This process's environment with ``changes`` (a value of None removes the variable)."""
    env = dict(os.environ)
    for name, value in changes.items():
        if value is None:
            env.pop(name, None)
        else:
            env[name] = str(value)
    return env


def run_dermis(*argv, timeout: float = 120, **kwargs) -> subprocess.CompletedProcess:
    """``dermis ARGV`` in a subprocess, text output captured unless ``kwargs`` redirect it."""
    kwargs.setdefault("capture_output", "stdout" not in kwargs and "stderr" not in kwargs)
    return subprocess.run(dermis_command(*argv), text=True, timeout=timeout, **kwargs)


def python_lines(code: str, timeout: float = 120, **kwargs) -> list[str]:
    """Run ``code`` in a fresh interpreter; its stdout lines (fails on a non-zero exit)."""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, **kwargs)
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()
