"""requirements.lock covers what pyproject.toml asks for: every runtime, test and lint dependency is
pinned there, at a version its specifier accepts, with hashes (``pip install --require-hashes``).

A dependency added to or tightened in pyproject.toml without regenerating the lock (the command is
in the README) fails here rather than on the next fresh machine.
"""

import re
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
LOCK_TEXT = (ROOT / "requirements.lock").read_text()
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s\\;]+)", re.MULTILINE)


def _lock() -> dict[str, Version]:
    return {canonicalize_name(name): Version(version) for name, version in PIN.findall(LOCK_TEXT)}


def _requirements() -> list[str]:
    extras = PROJECT["optional-dependencies"]
    return [*PROJECT["dependencies"], *extras["test"], *extras["lint"]]


@pytest.mark.parametrize("text", _requirements())
def test_every_requirement_is_pinned_at_an_accepted_version(text):
    requirement = Requirement(text)
    pins = _lock()
    name = canonicalize_name(requirement.name)
    assert name in pins, f"{requirement.name} is not in requirements.lock: regenerate it (see the README)"
    assert requirement.specifier.contains(pins[name], prereleases=True), (
        f"requirements.lock pins {name}=={pins[name]}, outside {requirement.specifier}: regenerate it"
    )


def test_every_pin_has_hashes():
    # One entry per pin: its line and the indented hash and comment lines under it.
    pins = [entry for entry in re.split(r"\n(?=\S)", LOCK_TEXT) if PIN.match(entry)]
    assert len(pins) == len(_lock()) > 0
    for entry in pins:
        assert "--hash=sha256:" in entry, f"no hash for {entry.splitlines()[0]}"
