"""The installed distribution's version, read from its metadata.

``pyproject.toml`` is the one place the version is written. This module sits below every
subpackage, so the writers in :mod:`dermis.io` and :mod:`dermis.bake` stamp files with it without
importing the package root, and the metadata is read on the first call, not at import, to keep
``import dermis`` and the command line's start quick.
"""

from __future__ import annotations

from functools import cache


@cache
def dermis_version() -> str:
    """Version of the installed ``dermis`` distribution, e.g. ``"0.1.0"``.

    Returns ``"0+unknown"`` for a source tree on ``sys.path`` that was never installed.
    """
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("dermis")
    except PackageNotFoundError:
        return "0+unknown"
