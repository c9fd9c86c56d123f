"""Diffusion profiles: how far light spreads under the skin, per RGB channel, in millimetres.

``dermis.profile(name_or_path)`` returns a registered profile (``dermis.profiles.REGISTRY``) or one
saved to a JSON file with :func:`save_profile`.
"""

from __future__ import annotations

from dermis.profiles.base import Profile
from dermis.profiles.burley import Burley, profile_Burley2015_HDRP, profile_Burley2015_UE4
from dermis.profiles.gaussian_sum import GaussianSum, profile_dEon2007
from dermis.profiles.registry import REGISTRY, from_dict, load_profile, profile, save_profile

__all__ = [
    "Profile",
    "GaussianSum",
    "Burley",
    "REGISTRY",
    "profile",
    "from_dict",
    "load_profile",
    "save_profile",
    "profile_dEon2007",
    "profile_Burley2015_HDRP",
    "profile_Burley2015_UE4",
]
