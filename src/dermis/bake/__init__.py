"""Lookup-texture bakers: pre-integrated skin, penumbra, transmittance (and, from their own modules,
the separable kernel and zonal harmonics).

Every baker returns float32 arrays in linear colour, RGB last, with its axes documented in its
module; integrals run in float64.
"""

from dermis.bake.preintegrated import bake_preintegrated, evaluate_preintegrated
from dermis.bake.kernel import bake_kernel, burley_disk_samples, burley_disk_weights, kernel_from_profile
from dermis.bake.penumbra import bake_penumbra, evaluate_penumbra
from dermis.bake.transmittance import bake_transmittance
