"""Speed and accuracy of the LUT bakers against a plain midpoint rule and adaptive quadrature.

Run: ``.venv/bin/python benchmarks/bake.py`` (``--quick`` for fewer texels and repeats). For every
baker it prints the median time of several runs after a warm-up (the first call, which loads or
compiles the Numba kernel, is reported separately), the baseline timed in the same run, the
speed-up, and the largest absolute error of both against ``scipy.integrate.quad`` (tight
tolerances, ``points=`` at the kinks) at random texels.

Baselines (docs/preintegrated.md#how-dermis-integrates): a midpoint rule with 4096 samples per texel,
vectorised as a matrix product,

* ring / ue4 / penner-book: x over [-pi, pi] (penner-book: [-pi/2, pi/2], kernel K(c/sqrt(1.414))),
  D = sat(cos(theta + x)) @ K(2 r sin(|x|/2)) / sum K;
* sphere: polar angle a over [0, pi] with the closed-form azimuthal mean f(a, theta),
  D = f @ (R(2 r sin(a/2)) sin a) / sum;
* penumbra: a over the kernel's support, S = P'(p + a/w) @ K(|a|) / sum K, row by row;
* transmittance: no integral (closed form); the table shows the float32 rounding only.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import quad

import dermis
from _timing import median_seconds
from dermis.bake.penumbra import sharpened_penumbra

SAMPLES = 4096
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
BOOK_SCALE = 1.0 / np.sqrt(1.414)


# ----------------------------------------------------------------------------- timing
def timed(function, repeats):
    """(result, first-call seconds, median seconds after the warm-up)."""
    start = time.perf_counter()
    result = function()
    first = time.perf_counter() - start
    return result, first, median_seconds(function, repeats)


def axes(width, height, kappa_max):
    mu = 2.0 * (np.arange(width) + 0.5) / width - 1.0
    return mu, kappa_max * (np.arange(height) + 0.5) / height


# ----------------------------------------------------------------------------- baselines
def ring_baseline(profile, width, height, kappa_max=0.5, half_range=np.pi, chord_scale=1.0):
    mu, kappa = axes(width, height, kappa_max)
    x = -half_range + (np.arange(SAMPLES) + 0.5) * (2.0 * half_range / SAMPLES)
    lit = np.maximum(np.cos(np.arccos(mu)[:, None] + x[None, :]), 0.0)  # (w, S)
    chord = chord_scale * 2.0 * np.abs(np.sin(x / 2.0))[:, None] / kappa[None, :]  # (S, h)
    kernel = profile.line_integrated(chord)  # (S, h, 3)
    d = (lit @ kernel.reshape(SAMPLES, -1)).reshape(width, height, 3) / kernel.sum(axis=0)
    return d.transpose(1, 0, 2).astype(np.float32)


def azimuthal(a, theta):
    along, across = np.cos(theta) * np.cos(a), np.sin(theta) * np.sin(a)
    safe = np.where(across > 0.0, across, 1.0)
    cut = np.arccos(np.clip(-along / safe, -1.0, 1.0))
    partial = (along * cut + across * np.sin(cut)) / np.pi
    return np.where(along >= across, along, np.where(along <= -across, 0.0, partial))


def sphere_baseline(profile, width, height, kappa_max=0.5):
    mu, kappa = axes(width, height, kappa_max)
    a = (np.arange(SAMPLES) + 0.5) * (np.pi / SAMPLES)
    lit = azimuthal(a[None, :], np.arccos(mu)[:, None])  # (w, S)
    kernel = profile.reflectance(2.0 * np.sin(a / 2.0)[:, None] / kappa[None, :]) * np.sin(a)[:, None, None]
    d = (lit @ kernel.reshape(SAMPLES, -1)).reshape(width, height, 3) / kernel.sum(axis=0)
    return d.transpose(1, 0, 2).astype(np.float32)


def ue4_baseline(profile, width, height):
    mu, _ = axes(width, height, 0.5)
    rgb = ring_baseline(profile, width, height).astype(np.float64)
    return (rgb @ LUMINANCE - np.maximum(mu, 0.0))[..., None].astype(np.float32)


def penumbra_baseline(profile, width, height, max_inverse_width=2.0, sharpening=10.0):
    p = (np.arange(width) + 0.5) / width
    q = max_inverse_width * (np.arange(height) + 0.5) / height
    extent = float(np.max(profile.support_radius(1e-13)))
    a = -extent + (np.arange(SAMPLES) + 0.5) * (2.0 * extent / SAMPLES)
    kernel = profile.line_integrated(np.abs(a))  # (S, 3)
    kernel = kernel / kernel.sum(axis=0)
    out = np.empty((height, width, 3))
    for j, inverse_width in enumerate(q):
        out[j] = sharpened_penumbra(p[:, None] + a[None, :] * inverse_width, sharpening) @ kernel
    return out.astype(np.float32)


# ----------------------------------------------------------------------------- quadrature references
OPTIONS = dict(epsabs=1e-12, epsrel=1e-11, limit=500)


def support_angle(profile, radius, limit):
    half_chord = float(np.max(profile.support_radius(1e-12))) / (2.0 * radius)
    return limit if half_chord >= 1.0 else min(limit, 2.0 * np.arcsin(half_chord))


def ring_quad(profile, n_dot_l, curvature, half_range=np.pi, chord_scale=1.0):
    radius, theta = 1.0 / curvature, np.arccos(n_dot_l)
    x_max = support_angle(profile, radius / chord_scale, half_range)

    def kernel(x):
        return profile.line_integrated(chord_scale * 2.0 * radius * np.sin(x / 2.0))

    def lit(x):
        return max(0.0, np.cos(theta + x)) + max(0.0, np.cos(theta - x))

    kinks = sorted(v for v in (abs(np.pi / 2 - theta), np.pi / 2 + theta, 1.5 * np.pi - theta) if 0 < v < x_max)
    out = np.empty(3)
    for c in range(3):
        numerator = quad(lambda x, c=c: lit(x) * kernel(x)[c], 0.0, x_max, points=kinks or None, **OPTIONS)[0]
        out[c] = numerator / (2.0 * quad(lambda x, c=c: kernel(x)[c], 0.0, x_max, **OPTIONS)[0])
    return out


def sphere_quad(profile, n_dot_l, curvature):
    radius, theta = 1.0 / curvature, np.arccos(n_dot_l)
    a_max = support_angle(profile, radius, np.pi)

    def kernel(a):
        return profile.reflectance(2.0 * radius * np.sin(a / 2.0)) * np.sin(a)

    kinks = sorted(v for v in (abs(np.pi / 2 - theta), np.pi / 2 + theta, 1.5 * np.pi - theta) if 0 < v < a_max)
    out = np.empty(3)
    for c in range(3):
        numerator = quad(
            lambda a, c=c: float(azimuthal(a, theta)) * kernel(a)[c], 0.0, a_max, points=kinks or None, **OPTIONS
        )[0]
        out[c] = numerator / quad(lambda a, c=c: kernel(a)[c], 0.0, a_max, **OPTIONS)[0]
    return out


def penumbra_quad(profile, position, inverse_width, sharpening=10.0):
    extent = float(np.max(profile.support_radius(1e-13)))
    start = (0.5 - 0.5 / sharpening - position) / inverse_width
    edges = sorted(
        {-extent, extent, *[x for x in (0.0, start, start + 1 / (sharpening * inverse_width)) if -extent < x < extent]}
    )
    out = np.empty(3)
    for c in range(3):

        def kernel(a, c=c):
            return profile.line_integrated(abs(a))[c]

        def ramp(a, kernel=kernel):
            return float(sharpened_penumbra(position + a * inverse_width, sharpening)) * kernel(a)

        lit = sum(quad(ramp, lo, hi, **OPTIONS)[0] for lo, hi in zip(edges[:-1], edges[1:], strict=True))
        out[c] = lit / (2.0 * quad(kernel, 0.0, extent, **OPTIONS)[0])
    return out


def texel_errors(tables, reference, width, height, count, seed, to_point):
    rng = np.random.default_rng(seed)
    worst = [0.0] * len(tables)
    for _ in range(count):
        i, j = int(rng.integers(width)), int(rng.integers(height))
        expected = reference(*to_point(i, j))
        for k, table in enumerate(tables):
            worst[k] = max(worst[k], float(np.max(np.abs(table[j, i].astype(np.float64) - expected))))
    return worst


# ----------------------------------------------------------------------------- table
def row(label, size, fast, base, errors, first):
    speed = f"{base / fast:8.1f}x" if base else "      n/a"
    base_text = f"{base * 1e3:10.2f}" if base else "       n/a"
    base_error = f"{errors[1]:10.1e}" if len(errors) > 1 else "       n/a"
    print(
        f"| {label:<26} | {size:>9} | {fast * 1e3:9.2f} | {first * 1e3:9.1f} | {base_text} | {speed} "
        f"| {errors[0]:9.1e} | {base_error} |"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and quadrature texels")
    args = parser.parse_args()
    repeats, texels = (3, 40) if args.quick else (9, 200)
    deon, burley, dipole = dermis.profile("dEon2007"), dermis.profile("burley-hdrp"), dermis.profile("jensen-skin1")

    print(f"Median of {repeats} runs after one warm-up call ('first' includes loading/compiling the Numba")
    print(
        f"kernel on a cold cache); errors are max |LUT - quad| over {texels} random texels "
        "(fewer for Burley and the dipole)."
    )
    print()
    print(
        "| baker                      |      size | median ms |  first ms | base ms    |  speed-up "
        "| max error | base error |"
    )
    print(
        "|----------------------------|-----------|-----------|-----------|------------|-----------"
        "|-----------|------------|"
    )

    def lut_case(label, profile, geometry, size, baseline, reference, count, kappa_max=0.5):
        lut, first, fast = timed(lambda: dermis.bake_preintegrated(profile, size, size, geometry, kappa_max), repeats)
        base_lut, _, base = timed(lambda: baseline(profile, size, size), max(1, repeats // 3))
        mu, kappa = axes(size, size, kappa_max)
        errors = texel_errors([lut, base_lut], reference, size, size, count, size, lambda i, j: (mu[i], kappa[j]))
        row(label, f"{size}x{size}", fast, base, errors, first)

    lut_case("ring dEon2007", deon, "ring", 256, ring_baseline, lambda m, k: ring_quad(deon, m, k), texels)
    lut_case("ring dEon2007", deon, "ring", 512, ring_baseline, lambda m, k: ring_quad(deon, m, k), texels)
    lut_case("sphere dEon2007", deon, "sphere", 256, sphere_baseline, lambda m, k: sphere_quad(deon, m, k), texels)
    lut_case("sphere dEon2007", deon, "sphere", 512, sphere_baseline, lambda m, k: sphere_quad(deon, m, k), texels)

    def book_base(p, w, h):
        return ring_baseline(p, w, h, half_range=np.pi / 2, chord_scale=BOOK_SCALE)

    def book_ref(m, k):
        return ring_quad(deon, m, k, half_range=np.pi / 2, chord_scale=BOOK_SCALE)

    lut_case("penner-book dEon2007", deon, "penner-book", 256, book_base, book_ref, texels // 2)
    lut_case(
        "ue4 dEon2007",
        deon,
        "ue4",
        256,
        ue4_baseline,
        lambda m, k: np.array([ring_quad(deon, m, k) @ LUMINANCE - max(m, 0.0)]),
        texels // 2,
    )
    lut_case("ring burley-hdrp", burley, "ring", 256, ring_baseline, lambda m, k: ring_quad(burley, m, k), texels // 5)
    lut_case(
        "sphere burley-hdrp",
        burley,
        "sphere",
        256,
        sphere_baseline,
        lambda m, k: sphere_quad(burley, m, k),
        texels // 5,
    )
    lut_case("ring jensen-skin1", dipole, "ring", 256, ring_baseline, lambda m, k: ring_quad(dipole, m, k), texels // 5)
    lut_case(
        "sphere jensen-skin1",
        dipole,
        "sphere",
        256,
        sphere_baseline,
        lambda m, k: sphere_quad(dipole, m, k),
        texels // 5,
    )

    size = 256
    lut, first, fast = timed(lambda: dermis.bake_penumbra(deon, size, size), repeats)
    base_lut, _, base = timed(lambda: penumbra_baseline(deon, size, size), 1)
    p, q = (np.arange(size) + 0.5) / size, 2.0 * (np.arange(size) + 0.5) / size
    errors = texel_errors(
        [lut, base_lut], lambda a, b: penumbra_quad(deon, a, b), size, size, texels // 4, 5, lambda i, j: (p[i], q[j])
    )
    row("penumbra dEon2007", f"{size}x{size}", fast, base, errors, first)

    lut, first, fast = timed(lambda: dermis.bake_transmittance(deon, size), repeats)
    t = 8.15 * (np.arange(size) + 0.5) / size
    error = float(np.max(np.abs(lut - deon.transmittance(t))))
    row("transmittance dEon2007", f"{size}", fast, 0.0, [error], first)


if __name__ == "__main__":
    main()
