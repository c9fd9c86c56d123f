"""Spherical harmonics up to band 2 for light probes: projection, evaluation, windowing, lights.

One basis and sign convention throughout (:mod:`dermis.sh.basis`); scene axes +Y up for images
(:mod:`dermis.sh.projection`). Coefficient arrays are (9, 3): nine coefficients, RGB last, linear.
"""

from dermis.sh.basis import sh_basis, sh_evaluate, zonal_to_sh
from dermis.sh.environment import read_environment
from dermis.sh.irradiance import (
    DATA_LAMBERT_BAND_FACTORS,
    DATA_LAMBERT_ZH,
    sh_convolve_zonal,
    sh_irradiance,
    sh_irradiance_zonal,
)
from dermis.sh.lights import (
    sh_cone_light,
    sh_directional_light,
    sh_sphere_light,
    zh_cone,
)
from dermis.sh.probe_file import read_probe, write_probe
from dermis.sh.projection import (
    cubemap_band_limited_weights,
    cubemap_directions,
    cubemap_solid_angles,
    equirect_band_limited_weights,
    equirect_directions,
    equirect_solid_angles,
    sh_project,
    sh_render_cubemap,
    sh_render_equirect,
)
from dermis.sh.windowing import sh_window

__all__ = [
    "DATA_LAMBERT_BAND_FACTORS",
    "DATA_LAMBERT_ZH",
    "cubemap_band_limited_weights",
    "cubemap_directions",
    "cubemap_solid_angles",
    "equirect_band_limited_weights",
    "equirect_directions",
    "equirect_solid_angles",
    "read_environment",
    "read_probe",
    "sh_basis",
    "sh_cone_light",
    "sh_convolve_zonal",
    "sh_directional_light",
    "sh_evaluate",
    "sh_irradiance",
    "sh_irradiance_zonal",
    "sh_project",
    "sh_render_cubemap",
    "sh_render_equirect",
    "sh_sphere_light",
    "sh_window",
    "write_probe",
    "zh_cone",
    "zonal_to_sh",
]
