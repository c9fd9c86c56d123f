"""Named profiles and the JSON files users keep their own in.

A profile file is a JSON object with a ``"kind"`` (the family) and that family's parameters, as
written by :func:`save_profile`; ``"format": "dermis-profile"`` and a ``"version"`` mark it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

from dermis.errors import DermisError
from dermis.profiles.base import Profile
from dermis.profiles.burley import Burley, profile_Burley2015_HDRP, profile_Burley2015_UE4
from dermis.profiles.gaussian_sum import GaussianSum, profile_dEon2007

#: Registered profiles by name: each value builds a fresh profile.
REGISTRY: dict[str, Callable[[], Profile]] = {
    "dEon2007": profile_dEon2007,
    "burley-hdrp": profile_Burley2015_HDRP,
    "burley-ue4": profile_Burley2015_UE4,
}

#: Families by the ``"kind"`` written in profile files.
FAMILIES: dict[str, type[Profile]] = {
    GaussianSum.kind: GaussianSum,
    Burley.kind: Burley,
}

FILE_FORMAT = "dermis-profile"
FILE_VERSION = 1


def from_dict(data: dict) -> Profile:
    """Build a profile from the dictionary that :meth:`Profile.to_dict` writes."""
    if not isinstance(data, dict):
        raise DermisError("a profile must be a JSON object")
    kind = data.get("kind")
    if kind not in FAMILIES:
        raise DermisError(f"unknown profile kind {kind!r}; expected one of {', '.join(FAMILIES)}")
    try:
        return FAMILIES[kind].from_dict(data)
    except (KeyError, TypeError, ValueError) as error:
        if isinstance(error, DermisError):
            raise
        raise DermisError(f"malformed {kind} profile: {error}") from None


def load_profile(path) -> Profile:
    """Read a profile JSON file written by :func:`save_profile` (or by hand)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DermisError(f"profile file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as error:
        raise DermisError(f"cannot read profile file {path}: {error}") from None
    except json.JSONDecodeError as error:
        raise DermisError(f"malformed profile file {path}: {error}") from None
    return from_dict(data)


def save_profile(profile_: Profile, path) -> Path:
    """Write ``profile_`` as JSON to ``path`` atomically; returns the path."""
    from dermis.io.atomic import atomic_write_text

    data = {"format": FILE_FORMAT, "version": FILE_VERSION, **profile_.to_dict()}
    return atomic_write_text(path, json.dumps(data, indent=2) + "\n")


def profile(name_or_path) -> Profile:
    """A registered profile by name, or one loaded from a JSON file.

    Parameters
    ----------
    name_or_path : str, Path or Profile
        A key of :data:`REGISTRY` (e.g. ``"dEon2007"``), a path to a profile file, or a profile
        (returned as is).
    """
    if isinstance(name_or_path, Profile):
        return name_or_path
    key = str(name_or_path)
    if key in REGISTRY:
        return REGISTRY[key]()
    path = Path(key)
    if path.suffix.lower() == ".json" or path.exists():
        return load_profile(path)
    raise DermisError(f"unknown profile {key!r}: use one of {', '.join(REGISTRY)} or a profile .json file")
