"""Transmittance lookup: light that crosses a slab of skin, as a 1-D texture over thickness.

Texel i holds ``profile.transmittance(t)`` at t = max_thickness (i + 0.5) / size mm (texel
centres), per RGB channel, linear, float32. The closed forms live with the profiles:

* Gaussian sums: Jimenez et al. (2010, eq. 4), T(d) = sum_k w_k exp(-d^2 / v_k), the form that
  SSSSTransmittance evaluates (:meth:`dermis.profiles.GaussianSum.transmittance`);
* Burley: Christensen & Burley (2015), T(t) = (A/4)(exp(-t/d) + 3 exp(-t/3d))
  (:meth:`dermis.profiles.Burley.transmittance`);
* other families: their own form or A (1 - CDF(t)).

A shader reads it with u = thickness / max_thickness (clamped): texel centres make u = 0 return
the first texel, so the LUT is exact at t = max_thickness / (2 size) and linear interpolation
between centres elsewhere.

References
----------
.. [1] Jimenez, J., Whelan, D., Sundstedt, V., Gutierrez, D. (2010). Real-time realistic skin
   translucency. IEEE Computer Graphics and Applications 30(4), 32-41. Equation 4.
.. [2] Christensen, P. H., Burley, B. (2015). Approximate reflectance profiles for efficient
   subsurface scattering. Pixar Technical Memo 15-04, section 5.
.. [3] Unity Technologies (2018-2023). High Definition Render Pipeline, default skin diffusion
   profile: thickness remap 0 to 8.15 mm.
"""

from __future__ import annotations

import numpy as np

from dermis.profiles import profile as _lookup_profile
from dermis.validation import Range, real, texel_count

#: Default thickness at the far edge of the LUT, mm (the top of Unity HDRP's skin thickness remap [3]_).
DEFAULT_MAX_THICKNESS_MM = 8.15

#: Accepted max_thickness_mm (a slab up to 1 m thick), mm.
THICKNESS_MM = Range(0.0, 1000.0, "mm", low_open=True)


def bake_transmittance(profile, size: int, max_thickness_mm: float = DEFAULT_MAX_THICKNESS_MM) -> np.ndarray:
    """Bake the 1-D transmittance LUT T(t).

    Parameters
    ----------
    profile : Profile or str
        Diffusion profile or a name for :func:`dermis.profile`.
    size : int
        Number of texels, 1..8192.
    max_thickness_mm : float
        Thickness at the far edge of the last texel, mm, in (0, 1000]: texel i holds
        t = max_thickness_mm (i + 0.5) / size.

    Returns
    -------
    ndarray, shape (size, 3), float32
        Linear transmittance per RGB channel, in [0, A] and non-increasing in t.

    Examples
    --------
    >>> bake_transmittance("burley-hdrp", 4, 8.0).shape
    (4, 3)
    """
    size = texel_count(size, "size")
    max_thickness = real(max_thickness_mm, "max_thickness_mm", THICKNESS_MM)
    profile_ = _lookup_profile(profile)
    thickness = max_thickness * (np.arange(size) + 0.5) / size
    table = np.asarray(profile_.transmittance(thickness), dtype=np.float64)
    return np.ascontiguousarray(table, dtype=np.float32)
