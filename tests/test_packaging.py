"""The wheel ships every file the package reads: shaders, scenes, meshes and their licence texts.

A package-data glob that matches nothing, or a data folder no glob covers, passes every test run from
the source tree (which reads ``src/dermis`` directly) and breaks only an installed copy. So this builds
the wheel from a copy of the sources with the installed setuptools and compares its file list with the
tree, and checks each glob in ``[tool.setuptools.package-data]`` on its own.
"""

import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "src"
PACKAGE_DATA = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]


def _shipped_files() -> set[str]:
    """Paths under src/ (as a wheel names them) of every file a user's installation needs."""
    shipped = set()
    for path in (SOURCE / "dermis").rglob("*"):
        if path.is_file() and "__pycache__" not in path.parts and path.suffix not in (".pyc", ".pyo"):
            shipped.add(path.relative_to(SOURCE).as_posix())
    return shipped


@pytest.mark.parametrize(
    "package, pattern", [(package, pattern) for package, patterns in PACKAGE_DATA.items() for pattern in patterns]
)
def test_each_package_data_glob_matches_files(package, pattern):
    folder = SOURCE.joinpath(*package.split("."))
    assert (folder / "__init__.py").is_file(), f"{package} is not a package of src/"
    assert any(path.is_file() for path in folder.glob(pattern)), f"{package}: {pattern!r} matches no file"


@pytest.fixture(scope="module")
def wheel_names(tmp_path_factory) -> set[str]:
    work = tmp_path_factory.mktemp("wheel")
    tree = work / "tree"
    tree.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, tree / name)
    shutil.copytree(SOURCE, tree / "src", ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"))
    out = work / "dist"
    # The PEP 517 hook itself, with the setuptools the lock installs: no network, no isolation.
    build = f"from setuptools import build_meta; print(build_meta.build_wheel({str(out)!r}))"
    done = subprocess.run(
        [sys.executable, "-c", build], cwd=tree, capture_output=True, text=True, timeout=300, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    wheel = out / done.stdout.strip().splitlines()[-1]
    with zipfile.ZipFile(wheel) as archive:
        return set(archive.namelist())


def test_wheel_holds_every_file_of_the_package(wheel_names):
    expected = _shipped_files()
    assert any(name.endswith(".frag") for name in expected) and any(name.endswith(".toml") for name in expected)
    missing = sorted(expected - wheel_names)
    assert not missing, f"not in the wheel: {missing}"


def test_wheel_holds_nothing_outside_the_package(wheel_names):
    outside = sorted(name for name in wheel_names if not name.startswith(("dermis/", "dermis-")))
    assert not outside, f"unexpected files in the wheel: {outside}"
