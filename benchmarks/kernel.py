"""Time and accuracy of the separable SSS kernels, the Burley disk samples and the skin kit.

Run: ``.venv/bin/python benchmarks/kernel.py``. Every time is the median of several runs after a
warm-up.

* Jimenez kernels: :func:`dermis.bake.kernel.bake_kernel` against a baseline timed in the same run,
  a scalar Python loop over the taps written from the published recipe (what a line-by-line port
  of SeparableSSS.cpp's ``calculateKernel`` does), with the largest relative difference between
  the two.
* Profile kernels: :func:`dermis.bake.kernel.kernel_from_profile` with its error against
  references computed here: for d'Eon's Gaussian sum the exact cell integrals of its 1-D marginal
  (sums of erf), for Burley's profile the strip integrals by adaptive quadrature
  (scipy.integrate.quad).
* Burley disks and the whole kit (d'Eon profile, 256 x 256 LUTs).
"""

from __future__ import annotations

import math
import tempfile

import numpy as np
from scipy import integrate, special

import dermis
from _timing import median_seconds
from dermis.bake.kernel import (
    bake_kernel,
    burley_disk_samples,
    burley_disk_weights,
    kernel_from_profile,
)
from dermis.bake.kit import bake_kit

# The recipe's constants, typed for the baseline (d'Eon red channel without its narrowest term).
VARIANCES = (0.0484, 0.187, 0.567, 1.99, 7.41)
WEIGHTS = (0.100, 0.118, 0.113, 0.358, 0.078)


def scalar_kernel(samples, strength=(0.48, 0.41, 0.28), falloff=(1.0, 0.37, 0.3)):
    """The published recipe, one tap and one channel at a time, in plain Python floats."""
    extent = 3.0 if samples > 20 else 2.0
    step = 2.0 * extent / (samples - 1)
    offsets = []
    for i in range(samples):
        o = -extent + i * step
        offsets.append(math.copysign(o * o / extent, o) if o != 0.0 else 0.0)
    rows = []
    for i, x in enumerate(offsets):
        left = abs(x - offsets[i - 1]) if i > 0 else 0.0
        right = abs(x - offsets[i + 1]) if i < samples - 1 else 0.0
        area = 0.5 * (left + right)
        row = []
        for c in range(3):
            r = x / (0.001 + falloff[c])
            value = sum(
                w * math.exp(-r * r / (2 * v)) / (2 * math.pi * v) for v, w in zip(VARIANCES, WEIGHTS, strict=True)
            )
            row.append(area * value)
        rows.append(row + [x])
    middle = samples // 2
    rows = [rows[middle]] + rows[:middle] + rows[middle + 1 :]
    for c in range(3):
        total = sum(row[c] for row in rows)
        for row in rows:
            row[c] /= total
        rows[0][c] = 1.0 - strength[c] + strength[c] * rows[0][c]
        for row in rows[1:]:
            row[c] *= strength[c]
    return np.array(rows)


def cell_edges(kernel):
    offsets = np.sort(kernel[:, 3].astype(np.float64))
    return offsets, np.concatenate([[offsets[0]], 0.5 * (offsets[1:] + offsets[:-1]), [offsets[-1]]])


def gaussian_reference(profile, kernel):
    """Exact cell integrals of a Gaussian sum's 1-D marginal, normalised, ascending offsets."""
    variances, weights = profile.gaussians
    _, edges = cell_edges(kernel)
    scale = np.sqrt(2.0 * variances)
    lo, hi = np.abs(edges[:-1, None]) / scale, np.abs(edges[1:, None]) / scale
    # erfc differences away from the centre keep the tails' relative accuracy (erf -> 1 there).
    outer = 0.5 * np.abs(special.erfc(lo) - special.erfc(hi))
    straddle = (edges[:-1] < 0) & (edges[1:] > 0)
    cells = np.where(straddle[:, None], 0.5 * (special.erf(lo) + special.erf(hi)), outer) @ weights
    return cells / cells.sum(axis=0)


def burley_reference(profile, kernel):
    """Strip integrals of Burley's profile by adaptive quadrature, normalised, ascending offsets."""
    _, edges = cell_edges(kernel)

    def strip(h, d):
        def density(r):
            return (np.exp(-r / d) + np.exp(-r / (3 * d))) / (4 * d)

        if h <= 0.0:
            return -strip(-h, d)
        inside = integrate.quad(density, 0, h, epsabs=1e-14, epsrel=1e-12)[0]
        beyond = integrate.quad(
            lambda r: density(r) * 2 * np.arcsin(h / r) / np.pi, h, np.inf, limit=400, epsabs=1e-14, epsrel=1e-12
        )[0]
        return 0.5 * (inside + beyond)  # mass in 0 < x < h

    table = np.array([[strip(h, d) for d in profile.shape_distance] for h in edges])
    cells = np.diff(table, axis=0)
    return cells / cells.sum(axis=0)


def max_relative(kernel, reference):
    ascending = kernel[np.argsort(kernel[:, 3])][:, :3].astype(np.float64)
    return float(np.max(np.abs(ascending - reference) / np.maximum(reference, 1e-300)))


def main() -> None:
    print("Jimenez separable kernel (median of runs)")
    print(f"{'taps':>5} {'dermis ms':>10} {'scalar ms':>10} {'speed-up':>9} {'max rel diff':>13}")
    for samples in (11, 17, 25, 63):
        fast = median_seconds(lambda samples=samples: bake_kernel(samples))
        slow = median_seconds(lambda samples=samples: scalar_kernel(samples))
        diff = np.max(
            np.abs(bake_kernel(samples) - scalar_kernel(samples)) / np.abs(scalar_kernel(samples)).clip(1e-30)
        )
        print(f"{samples:5d} {fast * 1e3:10.3f} {slow * 1e3:10.3f} {slow / fast:9.1f} {diff:13.2e}")

    print("\nkernel_from_profile against references")
    print(f"{'profile':>12} {'taps':>5} {'ms':>8} {'max rel error':>14}  reference")
    for name, reference, label in (
        ("dEon2007", gaussian_reference, "erf cell integrals"),
        ("burley-hdrp", burley_reference, "scipy quad strips"),
    ):
        profile = dermis.profile(name)
        for samples in (11, 17, 25):
            seconds = median_seconds(lambda profile=profile, samples=samples: kernel_from_profile(profile, samples))
            kernel = kernel_from_profile(profile, samples)
            error = max_relative(kernel, reference(profile, kernel))
            print(f"{name:>12} {samples:5d} {seconds * 1e3:8.3f} {error:14.2e}  {label}")

    print("\nBurley disk samples and weights (burley-hdrp)")
    print(f"{'count':>6} {'ms':>8}")
    profile = dermis.profile("burley-hdrp")
    for count in (20, 40, 80, 1024):
        seconds = median_seconds(lambda count=count: burley_disk_weights(profile, burley_disk_samples(profile, count)))
        print(f"{count:6d} {seconds * 1e3:8.3f}")

    print("\nWhole kit, dEon2007, 256 x 256 LUTs")
    with tempfile.TemporaryDirectory() as folder:
        seconds = median_seconds(lambda: bake_kit("dEon2007", folder), repeats=3)
        files = len(bake_kit("dEon2007", folder))
    print(f"{files} files in {seconds:.2f} s (median of 3)")


if __name__ == "__main__":
    main()
