"""Lookup-texture bakers: pre-integrated skin, penumbra, transmittance, the separable SSS kernel
and the skin zonal-harmonics transfer, one module each.

Every baker returns float32 arrays in linear colour, RGB last, with its axes documented in its
module; integrals run in float64.
"""

from dermis.bake.kernel import (
    bake_kernel,
    burley_disk_samples,
    burley_disk_weights,
    kernel_from_profile,
)
from dermis.bake.penumbra import bake_penumbra, evaluate_penumbra
from dermis.bake.preintegrated import bake_preintegrated, evaluate_preintegrated
from dermis.bake.transmittance import bake_transmittance
from dermis.bake.zh import bake_zh

__all__ = [
    "bake_kernel",
    "bake_penumbra",
    "bake_preintegrated",
    "bake_transmittance",
    "bake_zh",
    "burley_disk_samples",
    "burley_disk_weights",
    "evaluate_penumbra",
    "evaluate_preintegrated",
    "kernel_from_profile",
]
