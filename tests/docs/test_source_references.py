"""Test files that the package's docstrings and shader headers point readers to exist."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_REFERENCE = re.compile(r"\btests/[A-Za-z0-9_/]+\.py\b")
_SUFFIXES = (".py", ".glsl", ".hlsl", ".frag", ".vert", ".md")


def test_every_cited_test_file_exists():
    cited = {}
    for path in sorted((ROOT / "src" / "dermis").rglob("*")):
        if path.suffix in _SUFFIXES and "__pycache__" not in path.parts:
            for match in _REFERENCE.findall(path.read_text(encoding="utf-8")):
                cited.setdefault(match, path.relative_to(ROOT))
    assert cited, "no test file is cited at all: the pattern is wrong"
    missing = {name: str(source) for name, source in cited.items() if not (ROOT / name).is_file()}
    assert not missing, f"cited but missing: {missing}"
