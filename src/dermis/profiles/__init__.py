"""Diffusion profiles: how far light spreads under the skin, per RGB channel, in millimetres.

Families: :class:`GaussianSum` (d'Eon & Luebke 2007), :class:`Burley` (Christensen & Burley 2015),
:class:`Dipole` (Jensen et al. 2001) and :class:`Tabulated` (measured data from a CSV).
``dermis.profile(name_or_path)`` returns a registered profile (``dermis.profiles.REGISTRY``), one
saved to a JSON file with :func:`save_profile`, or a CSV table. :func:`dermis.profiles.fit.fit_gaussians`
fits a sum of Gaussians to any of them.
"""

from __future__ import annotations

from dermis.profiles.base import Profile
from dermis.profiles.burley import (
    Burley,
    profile_Burley2015_HDRP,
    profile_Burley2015_UE4,
)
from dermis.profiles.dipole import (
    Dipole,
    profile_Jensen2001_skin1,
    profile_Jensen2001_skin2,
)
from dermis.profiles.gaussian_sum import GaussianSum, profile_dEon2007
from dermis.profiles.registry import (
    REGISTRY,
    from_dict,
    load_profile,
    profile,
    save_profile,
)
from dermis.profiles.tabulated import Tabulated

__all__ = [
    "Profile",
    "GaussianSum",
    "Burley",
    "Dipole",
    "Tabulated",
    "REGISTRY",
    "profile",
    "from_dict",
    "load_profile",
    "save_profile",
    "profile_dEon2007",
    "profile_Burley2015_HDRP",
    "profile_Burley2015_UE4",
    "profile_Jensen2001_skin1",
    "profile_Jensen2001_skin2",
]
