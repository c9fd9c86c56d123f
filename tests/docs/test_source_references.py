"""What the code, tests and benchmarks point readers to exists inside the repository.

Test files cited by the package's docstrings and shader headers, and the project's notes in
``docs/``: every ``docs/<file>.md`` and ``docs/<file>.md#<section>`` cited in src/, tests/ or
benchmarks/, and every link between the notes, names a file and a heading that exist. Nothing may
cite notes that live outside the repository.
"""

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


_SOURCES = ("src", "tests", "benchmarks")
_TEXT_SUFFIXES = _SUFFIXES + (".toml", ".txt")
_DOCS_CITATION = re.compile(r"\bdocs/([A-Za-z0-9_-]+\.md)(?:#([a-z0-9_-]+))?")
_DOCS_LINK = re.compile(r"\]\(([A-Za-z0-9_-]+\.md)(?:#([a-z0-9_-]+))?\)")


def _source_files():
    for top in _SOURCES:
        for path in sorted((ROOT / top).rglob("*")):
            parts = set(path.parts)
            if path.suffix in _TEXT_SUFFIXES and not parts & {"__pycache__", "node_modules"} and path.is_file():
                yield path


def _anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(document: Path) -> set[str]:
    text = document.read_text(encoding="utf-8")
    return {_anchor(line.lstrip("#")) for line in text.splitlines() if re.match(r"#{1,6} ", line)}


def _missing(citations):
    """{citation: where} for cited files or sections that do not exist in docs/."""
    missing = {}
    for (name, section), where in citations.items():
        document = ROOT / "docs" / name
        if not document.is_file() or (section and section not in _anchors(document)):
            missing[f"docs/{name}" + (f"#{section}" if section else "")] = where
    return missing


def test_anchor_follows_github():
    assert _anchor(" 2. Burley's normalised diffusion ") == "2-burleys-normalised-diffusion"
    assert _anchor("Band factors of a sphere") == "band-factors-of-a-sphere"


def test_every_cited_docs_file_and_section_exists():
    cited = {}
    for path in _source_files():
        for match in _DOCS_CITATION.finditer(path.read_text(encoding="utf-8")):
            cited.setdefault(match.groups(), str(path.relative_to(ROOT)))
    assert cited, "nothing cites docs/ at all: the pattern is wrong"
    assert not _missing(cited), f"cited but missing: {_missing(cited)}"


def test_links_between_the_notes_resolve():
    documents = sorted((ROOT / "docs").glob("*.md"))
    assert (ROOT / "docs" / "README.md") in documents
    links = {}
    for document in documents:
        for match in _DOCS_LINK.finditer(document.read_text(encoding="utf-8")):
            links.setdefault(match.groups(), document.name)
    assert links, "the notes link to nothing: the pattern is wrong"
    assert not _missing(links), f"broken links: {_missing(links)}"
    # the index lists every note
    index = (ROOT / "docs" / "README.md").read_text(encoding="utf-8")
    assert all(f"({document.name})" in index for document in documents if document.name != "README.md")


def test_nothing_points_outside_the_repository():
    # notes users do not have: the shared folder beside the checkout, or unnamed external notes
    outside = re.compile(
        "|".join([r"\.\./shared\b", r"\bshared/(?:reference|design|background)\b", "reference " + "notes"])
    )
    offenders = {}
    for path in _source_files():
        if path != Path(__file__).resolve():
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if outside.search(line):
                    offenders.setdefault(str(path.relative_to(ROOT)), []).append(number)
    assert not offenders, f"points outside the repository (document it in docs/ instead): {offenders}"
