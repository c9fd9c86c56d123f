"""Time and error of the skin ZH transfer methods: exact sphere, ring, and the 2017 Monte Carlo.

Run: ``.venv/bin/python benchmarks/zh.py``. Bakes the full 256-curvature LUT of d'Eon's profile
(kappa_max = 0.5/mm) with each method and prints the median time of several runs after a warm-up,
next to the 2017 blog's method (``seed-mc``, 30000 samples per texel) as the baseline.

Errors are max |z_l - reference| over bands, texels and channels, against references computed here
by adaptive quadrature (scipy.integrate.quad, tolerance 1e-12):

* sphere: s_l = Int rho(s) P_l(1 - s^2 / 2r^2) ds / Int rho ds over the chord s in [0, 2r], at every
  one of the 256 texels;
* ring: z_l = Int k(x) g_l(x) dx / Int k dx (the ring kernel k against the closed-form-in-theta
  projection g_l of the clamped cosine; integration order swapped relative to the method), at 8
  texels spread over the LUT.

The last two rows time the same ring and seed-mc transfers built the way dermis did before its
grid evaluation (``evaluate_preintegrated`` point by point, ``np.interp`` row by row), and give the
largest difference to the current path.

For ``seed-mc`` the table splits the error into its bias (the part of the ring transfer past
theta = 90 degrees that it never samples) and its noise (RMS over several seeds of the difference
to the ring transfer restricted to the upper hemisphere).
"""

from __future__ import annotations

import numpy as np
from scipy import integrate

import dermis
from _timing import median_seconds
from dermis.bake.preintegrated import evaluate_preintegrated
from dermis.bake.zh import (
    _project_zonal,
    _terminator_rule,
    bake_zh,
    lut_curvatures,
    zh_ring,
    zh_seed_mc,
)
from dermis.sh import DATA_LAMBERT_ZH

WIDTH = 256
KAPPA_MAX = 0.5
SAMPLES = 30000
REPEATS = 7
SEEDS = 4
LEGENDRE = (lambda m: 1.0, lambda m: m, lambda m: 0.5 * (3.0 * m * m - 1.0))
ZH_NORM = np.sqrt((2.0 * np.arange(3) + 1.0) / (4.0 * np.pi))


def sphere_reference(profile, curvature: np.ndarray) -> np.ndarray:
    """z_l on spheres by adaptive quadrature in chord length, shape (3, n, 3)."""
    out = np.empty((3, curvature.size, 3))
    for i, kappa in enumerate(curvature):
        radius = 1.0 / kappa
        edge = 2.0 * radius
        points = [p for p in (0.02, 0.08, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0) if p < edge]
        for c in range(3):

            def density(s, c=c):
                return 2.0 * np.pi * s * profile.reflectance(s)[c]

            total = integrate.quad(density, 0.0, edge, points=points, limit=400, epsabs=1e-14, epsrel=1e-12)[0]
            for band in range(3):
                moment = integrate.quad(
                    lambda s, band=band, density=density, radius=radius: (
                        density(s) * LEGENDRE[band](1.0 - 0.5 * (s / radius) ** 2)
                    ),
                    0.0,
                    edge,
                    points=points,
                    limit=400,
                    epsabs=1e-14,
                    epsrel=1e-12,
                )[0]
                out[band, i, c] = moment / total * DATA_LAMBERT_ZH[band]
    return out


def ring_reference(profile, curvature: np.ndarray) -> np.ndarray:
    """z_l of the ring over theta in [0, pi], integration order swapped, shape (3, n, 3)."""
    out = np.empty((3, curvature.size, 3))
    for i, kappa in enumerate(curvature):
        radius = 1.0 / kappa
        scale = np.sqrt(profile.gaussians[0].max()) / radius
        marks = [p for p in (0.003 * scale, 0.03 * scale, 0.3 * scale, scale, 0.5 * np.pi) if p < np.pi]
        points = sorted(set(marks) | {-p for p in marks} | {0.0})

        def g(x, band):
            total = 0.0
            for lo, hi in (
                (-0.5 * np.pi - x, 0.5 * np.pi - x),
                (1.5 * np.pi - x, 2.5 * np.pi - x),
                (-2.5 * np.pi - x, -1.5 * np.pi - x),
            ):
                a, b = max(lo, 0.0), min(hi, np.pi)
                if b > a:
                    total += integrate.quad(
                        lambda t: np.cos(t + x) * LEGENDRE[band](np.cos(t)) * np.sin(t), a, b, epsabs=1e-14
                    )[0]
            return 2.0 * np.pi * ZH_NORM[band] * total

        for c in range(3):

            def kernel(x, c=c, radius=radius):
                return profile.line_integrated(2.0 * radius * abs(np.sin(0.5 * x)))[c]

            norm = integrate.quad(kernel, -np.pi, np.pi, points=points, limit=400, epsabs=1e-14)[0]
            for band in range(3):
                out[band, i, c] = (
                    integrate.quad(
                        lambda x, band=band, kernel=kernel: kernel(x) * g(x, band),
                        -np.pi,
                        np.pi,
                        points=points,
                        limit=400,
                        epsabs=1e-13,
                    )[0]
                    / norm
                )
    return out


def ring_by_points(profile, curvature: np.ndarray) -> np.ndarray:
    """zh_ring from point evaluation of D at every (curvature, theta node)."""
    theta, weights = _terminator_rule(np.pi)
    values = evaluate_preintegrated(profile, np.cos(theta)[None, :], curvature[:, None], geometry="ring")
    return _project_zonal(values, theta, weights)


def seed_mc_by_rows(profile, curvature: np.ndarray, samples: int, seed: int) -> np.ndarray:
    """zh_seed_mc with a point-evaluated table and np.interp per row and channel."""
    rng = np.random.default_rng(seed)
    grid = np.linspace(0.0, 0.5 * np.pi, 2049)
    table = evaluate_preintegrated(profile, np.cos(grid)[None, :], curvature[:, None], geometry="ring")
    out = np.empty((3, curvature.size, 3))
    for row in range(curvature.size):
        theta = rng.uniform(0.0, 0.5 * np.pi, samples)
        values = np.stack([np.interp(theta, grid, table[row, :, c]) for c in range(3)], axis=-1)
        out[:, row] = _project_zonal(values[None], theta, np.full(samples, 0.5 * np.pi / samples))[:, 0]
    return out


def main() -> None:
    profile = dermis.profile("dEon2007")
    curvature = lut_curvatures(WIDTH, KAPPA_MAX)
    subset = np.linspace(0, WIDTH - 1, 8).astype(int)

    print(
        f"d'Eon 2007 profile, {WIDTH}-texel LUT, kappa_max = {KAPPA_MAX}/mm; median of {REPEATS} runs after a warm-up"
    )
    print("computing the quadrature references ...", flush=True)
    sphere_ref = sphere_reference(profile, curvature)
    ring_ref = ring_reference(profile, curvature[subset])

    sphere = bake_zh(profile, WIDTH, KAPPA_MAX).astype(np.float64)
    ring = zh_ring(profile, curvature)
    ring_upper = zh_ring(profile, curvature, theta_max=0.5 * np.pi)
    seeds = np.stack([zh_seed_mc(profile, curvature, SAMPLES, seed) for seed in range(SEEDS)])

    t_sphere = median_seconds(lambda: bake_zh(profile, WIDTH, KAPPA_MAX), REPEATS)
    t_ring = median_seconds(lambda: bake_zh(profile, WIDTH, KAPPA_MAX, method="ring"), repeats=3)
    t_mc = median_seconds(lambda: bake_zh(profile, WIDTH, KAPPA_MAX, method="seed-mc", samples=SAMPLES), repeats=3)

    t_ring_points = median_seconds(lambda: ring_by_points(profile, curvature), repeats=3)
    t_mc_rows = median_seconds(lambda: seed_mc_by_rows(profile, curvature, SAMPLES, 0), repeats=1)
    ring_change = np.abs(ring_by_points(profile, curvature) - ring).max()
    mc_change = np.abs(seed_mc_by_rows(profile, curvature, SAMPLES, 0) - seeds[0]).max()

    sphere_error = np.abs(sphere - sphere_ref).max()
    sphere_error_f64 = np.abs(dermis.bake.zh.zh_sphere(profile, curvature) - sphere_ref).max()
    ring_error = np.abs(ring[:, subset] - ring_ref).max()
    mc_vs_ring = np.abs(seeds - ring).max()
    mc_vs_sphere = np.abs(seeds - sphere_ref).max()
    bias = ring_upper - ring
    noise = np.sqrt(np.mean((seeds - ring_upper) ** 2))
    mc_mean_offset = np.abs(seeds.mean(axis=0) - ring_upper).max()

    rows = [
        (
            "sphere (exact band factors)",
            t_sphere,
            f"{sphere_error:.1e} as float32, {sphere_error_f64:.1e} in float64 (256 texels)",
        ),
        ("ring (Gauss-Legendre in theta)", t_ring, f"{ring_error:.1e} (8 texels)"),
        (
            f"seed-mc, {SAMPLES} samples (2017)",
            t_mc,
            f"{mc_vs_ring:.1e} vs ring, {mc_vs_sphere:.1e} vs sphere ({SEEDS} seeds)",
        ),
        ("ring, point evaluation (before)", t_ring_points, f"differs from ring by {ring_change:.1e}"),
        ("seed-mc, row by row (before)", t_mc_rows, f"differs from seed-mc by {mc_change:.1e} (seed 0)"),
    ]
    print()
    print(
        f"| {'method':<32} | {'time (ms)':>10} | {'seed-mc / this':>14} | {'max error vs quadrature reference':<52} |"
    )
    print(f"|{'-' * 34}|{'-' * 11}:|{'-' * 15}:|{'-' * 54}|")
    for label, seconds, error in rows:
        print(f"| {label:<32} | {seconds * 1e3:10.3f} | {t_mc / seconds:13.1f}x | {error:<52} |")
    print()
    print("seed-mc error budget (ZH units; Lambert z = 0.886, 1.023, 0.495):")
    print(
        f"  bias, ring over theta < 90 deg minus ring over the sphere: band 0 max {np.abs(bias[0]).max():.4f}, "
        f"band 1 max {np.abs(bias[1]).max():.4f}, band 2 max {np.abs(bias[2]).max():.4f} (at the highest curvature)"
    )
    print(
        f"  noise, RMS of seed-mc minus the upper-hemisphere ring over {SEEDS} seeds x {WIDTH} texels x 9: {noise:.2e}"
    )
    print(
        f"  mean of the {SEEDS} seeds minus the upper-hemisphere ring, max over {WIDTH * 9} entries: "
        f"{mc_mean_offset:.1e} "
        f"(pure noise gives about 3.5 x {noise:.1e} / sqrt({SEEDS}) = {3.5 * noise / np.sqrt(SEEDS):.1e})"
    )
    print(f"  sphere minus ring (geometry, not error): max {np.abs(sphere_ref - ring).max():.4f}")


if __name__ == "__main__":
    main()
