"""Band windows that damp the ringing of a truncated (band-2) SH expansion.

A window multiplies band l by w_l before evaluation. Truncating the SH of a sharp light at band 2
overshoots and rings; a window trades that ringing for blur. What each window does to the band-2
irradiance of one directional light of unit irradiance (exact values, irradiance as a function of
mu = cos(angle between the normal and the light); the true irradiance is max(mu, 0)):

==========  ========================  ===========  ==========  ==================================
window      w_l (l = 0, 1, 2)         at the light terminator  below zero
==========  ========================  ===========  ==========  ==================================
none        1, 1, 1                   1.0625       0.09375     dips to -0.0396 at mu = -8/15, then
                                                               rings back up to +0.0625 at mu = -1
hann        1, 0.75, 0.25             0.703        0.211       no ripple (monotone in mu), -0.0469
                                                               at mu = -1
lanczos     1, 0.827, 0.413           0.793        0.185       no ripple (monotone in mu), -0.0343
                                                               at mu = -1
==========  ========================  ===========  ==========  ==================================

Both windows remove the ripple (the rebound behind the object) at the cost of a dimmer, wider lobe:
a lower peak and a brighter terminator. Neither makes a single directional light non-negative
everywhere (that needs w_1 <= 0.5); the values are tested in ``tests/sh/test_irradiance.py``.

References
----------
.. [1] Sloan, P.-P. (2008). Stupid spherical harmonics (SH) tricks. GDC. Section "Windowing":
   Hann window w_l = (1 + cos(pi l / w)) / 2 and Lanczos sigma factors sin(pi l / w) / (pi l / w),
   here with w = L + 1 = 3.
"""

from __future__ import annotations

import numpy as np

from dermis.validation import Range, choice, real, reals

#: Cut-off w = L + 1 of the windows for band-2 SH (L = 2) [1]_.
CONSTANT_WINDOW_CUTOFF = 3.0


def window_hann(cutoff: float = CONSTANT_WINDOW_CUTOFF) -> np.ndarray:
    """Hann window w_l = (1 + cos(pi l / cutoff)) / 2 for l = 0, 1, 2 [1]_, shape (3,)."""
    bands = np.arange(3)
    return 0.5 * (1.0 + np.cos(np.pi * bands / real(cutoff, "cutoff", CUTOFF)))


def window_lanczos(cutoff: float = CONSTANT_WINDOW_CUTOFF) -> np.ndarray:
    """Lanczos sigma factors w_l = sinc(l / cutoff) for l = 0, 1, 2 [1]_, shape (3,)."""
    return np.sinc(np.arange(3) / real(cutoff, "cutoff", CUTOFF))


#: Accepted cut-offs w of the named windows.
CUTOFF = Range(0.0, 1e6, low_open=True)

#: Band factors of a window of one's own (a window attenuates; 1 keeps a band).
WINDOW_FACTOR = Range(0.0, 1.0)

#: Named windows, by the name ``window=`` accepts.
WINDOWS = {
    "none": lambda: np.ones(3),
    "hann": window_hann,
    "lanczos": window_lanczos,
}


def sh_window(window=None) -> np.ndarray:
    """Band factors (w_0, w_1, w_2) for ``window``.

    Parameters
    ----------
    window : None, str or array_like of shape (3,)
        ``None`` or ``"none"`` (no window), ``"hann"``, ``"lanczos"``, or three factors of one's own,
        each in [0, 1].

    Returns
    -------
    ndarray, shape (3,)
    """
    if window is None:
        return np.ones(3)
    if isinstance(window, str):
        return WINDOWS[choice(window, "SH window", WINDOWS)]()
    return reals(window, "SH window factors", WINDOW_FACTOR, shape=(3,))
