"""Checking what dermis wrote: a texture against its sidecar, a folder against its ``SHA256SUMS``.

A folder that dermis writes as one unit (the skin kit) holds ``SHA256SUMS``: one line per file,
``<sha256 hex>  <path relative to the folder>``, sorted by path, in the format that GNU
``sha256sum -c SHA256SUMS`` checks. :func:`verify` checks a folder against it, and every texture
against its sidecar's recorded size and SHA-256, and says what does not match.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable
from pathlib import Path

from dermis.errors import DermisError
from dermis.io.atomic import as_path
from dermis.io.reading import MAX_TEXT_FILE_BYTES, read_input_bytes, read_input_text
from dermis.io.sidecar import read_sidecar, sidecar_of, stale_reason

#: Name of the checksum list in a folder dermis writes as one unit.
MANIFEST_NAME = "SHA256SUMS"

_LINE = re.compile(r"([0-9a-f]{64})  (\S(?:.*\S)?)")

#: Problems :func:`verify` names in its message before it says "and N more".
_SHOWN = 5


def manifest_text(folder, paths: Iterable[Path]) -> str:
    """The ``SHA256SUMS`` text of ``paths`` (files inside ``folder``), sorted by relative path.

    Raises
    ------
    DermisError
        If a path is outside ``folder`` or its name holds a line break.
    """
    folder = Path(folder)
    lines = []
    for path in paths:
        try:
            relative = Path(path).relative_to(folder).as_posix()
        except ValueError:
            raise DermisError(f"{path} is not inside {folder}") from None
        if "\n" in relative or "\r" in relative:
            raise DermisError(f"{relative!r}: a file name with a line break cannot be listed in {MANIFEST_NAME}")
        lines.append((relative, hashlib.sha256(Path(path).read_bytes()).hexdigest()))
    return "".join(f"{digest}  {relative}\n" for relative, digest in sorted(lines))


def read_manifest(folder) -> dict[str, str] | None:
    """``{relative path: sha256}`` from ``folder/SHA256SUMS``, or None when there is none.

    Raises
    ------
    DermisError
        If a line is not ``<64 hex digits>  <path>``, or a path leaves the folder.
    """
    location = Path(folder) / MANIFEST_NAME
    if not location.is_file():
        return None
    listed = {}
    for number, line in enumerate(read_input_text(location, "checksum list").splitlines(), start=1):
        match = _LINE.fullmatch(line)
        if match is None:
            raise DermisError(f"{location}, line {number}: expected '<sha256>  <path>'")
        relative = match.group(2)
        if relative.startswith("/") or ".." in Path(relative).parts:
            raise DermisError(f"{location}, line {number}: {relative!r} is not a path inside the folder")
        listed[relative] = match.group(1)
    return listed


def _texture_problem(path: Path) -> str | None:
    """What is wrong between ``path`` and its sidecar, or None (files without sidecars pass)."""
    sidecar = read_sidecar(path)
    if sidecar is None:
        return None
    reason = stale_reason(sidecar, read_input_bytes(path, "texture file"))
    return None if reason is None else f"{path.name}: the sidecar is stale ({reason})"


def verify(path) -> list[Path]:
    """Check a texture against its sidecar, or a folder against its ``SHA256SUMS``.

    Parameters
    ----------
    path : str or Path
        A texture file (it must have a sidecar ``<path>.json``) or a folder with ``SHA256SUMS``.

    Returns
    -------
    list of Path
        The files checked.

    Raises
    ------
    DermisError
        Naming what does not match: a missing or changed file, a file the list does not name, a
        texture whose sidecar describes other contents (a stale pair).
    """
    path = as_path(path)
    if path.is_dir():
        return _verify_folder(path)
    if not path.exists():
        raise DermisError(f"nothing to verify: {path} does not exist")
    if not sidecar_of(path).exists():
        raise DermisError(f"{path} has no sidecar {sidecar_of(path).name}; dermis cannot check it")
    problem = _texture_problem(path)
    if problem is not None:
        raise DermisError(problem)
    return [path]


def _verify_folder(folder: Path) -> list[Path]:
    listed = read_manifest(folder)
    if listed is None:
        raise DermisError(f"{folder} has no {MANIFEST_NAME}; only folders dermis writes whole (kits) can be checked")
    problems = []
    present = {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file() and p.name != MANIFEST_NAME}
    for relative in sorted(present - set(listed)):
        problems.append(f"{relative}: not in {MANIFEST_NAME}")
    checked = []
    for relative, digest in sorted(listed.items()):
        file = folder / relative
        if relative not in present:
            problems.append(f"{relative}: missing")
            continue
        data = read_input_bytes(file, "file", limit=max(MAX_TEXT_FILE_BYTES, file.stat().st_size))
        if hashlib.sha256(data).hexdigest() != digest:
            problems.append(f"{relative}: changed since the folder was written")
        checked.append(file)
    for file in checked:
        if file.suffix != ".json" and sidecar_of(file).exists():
            problem = _texture_problem(file)
            if problem is not None:
                problems.append(problem)
    if problems:
        more = f"; and {len(problems) - _SHOWN} more" if len(problems) > _SHOWN else ""
        raise DermisError(f"{folder} does not match its {MANIFEST_NAME}: " + "; ".join(problems[:_SHOWN]) + more)
    return checked
