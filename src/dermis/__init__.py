"""dermis: skin shading for real-time graphics.

Diffusion profiles (:mod:`dermis.profiles`), lookup-texture bakers (:mod:`dermis.bake`),
spherical harmonics for light probes (:mod:`dermis.sh`), texture files (:mod:`dermis.io`), a
headless renderer (:mod:`dermis.render`) and ground-truth references (:mod:`dermis.reference`).

Conventions used everywhere: distances in millimetres, curvature in 1/mm, colours linear
Rec.709/sRGB primaries with no transfer function unless a function says otherwise, arrays with the
RGB channel last.
"""

from importlib import import_module

from dermis.errors import DermisError
from dermis.profiles import profile

__version__ = "0.1.0"

# Public functions that live in submodules, imported on first use so that ``import dermis`` stays
# fast and a missing optional GL stack never breaks the numerical core.
_LAZY_ATTRIBUTES = {
    "bake_preintegrated": "dermis.bake.preintegrated",
    "evaluate_preintegrated": "dermis.bake.preintegrated",
    "evaluate_preintegrated_grid": "dermis.bake.preintegrated",
    "bake_penumbra": "dermis.bake.penumbra",
    "evaluate_penumbra": "dermis.bake.penumbra",
    "bake_transmittance": "dermis.bake.transmittance",
    "bake_kernel": "dermis.bake.kernel",
    "bake_zh": "dermis.bake.zh",
    "fit_gaussians": "dermis.profiles.fit",
    "read_texture": "dermis.io",
    "write_texture": "dermis.io",
    "sh_project": "dermis.sh",
    "sh_irradiance": "dermis.sh",
    "render_scene": "dermis.render",
}


def __getattr__(name):
    if name in _LAZY_ATTRIBUTES:
        return getattr(import_module(_LAZY_ATTRIBUTES[name]), name)
    raise AttributeError(f"module 'dermis' has no attribute {name!r}")


__all__ = ["DermisError", "profile", "__version__", *_LAZY_ATTRIBUTES]
