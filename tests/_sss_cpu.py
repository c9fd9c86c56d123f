"""NumPy evaluation of the screen-space SSS passes, for the tests that check the GPU against it.

Each function repeats, pixel by pixel, the weighted sum a shader computes (post_sss_separable.frag
with SSSS_SURFACE_WEIGHTS 1, post_sss_disk.frag), with OpenGL's sampling rules: images in GL
order (row 0 at v = 0, the bottom), bilinear filtering with clamp-to-edge for colours and the 1-D
tables, nearest filtering for the G-buffer, texel centres at (i + 0.5) / size.
"""

from __future__ import annotations

import numpy as np

GOLDEN_ANGLE = 2.399963229728653


def bilinear(image, u, v):
    """GL LINEAR + CLAMP_TO_EDGE lookup of an (H, W, C) image at texture coordinates u, v."""
    height, width = image.shape[:2]
    x = np.clip(u * width - 0.5, 0.0, width - 1.0)
    y = np.clip(v * height - 0.5, 0.0, height - 1.0)
    x0 = np.minimum(np.floor(x).astype(int), max(width - 2, 0))
    y0 = np.minimum(np.floor(y).astype(int), max(height - 2, 0))
    x1, y1 = np.minimum(x0 + 1, width - 1), np.minimum(y0 + 1, height - 1)
    tx, ty = (x - x0)[..., None], (y - y0)[..., None]
    top = image[y0, x0] * (1 - tx) + image[y0, x1] * tx
    bottom = image[y1, x0] * (1 - tx) + image[y1, x1] * tx
    return top * (1 - ty) + bottom * ty


def nearest(image, u, v):
    height, width = image.shape[:2]
    x = np.clip(np.floor(u * width).astype(int), 0, width - 1)
    y = np.clip(np.floor(v * height).astype(int), 0, height - 1)
    return image[y, x]


def table(values, u):
    """A 1-D table (n, C) read with linear filtering at u."""
    return bilinear(values[None], u, np.full_like(u, 0.5))


class Screen:
    """The inputs of a pass, in GL order, and the camera numbers the shaders get."""

    def __init__(self, image, depth, skin, fov_y, normals=None):
        self.color = np.asarray(image, np.float64)[::-1]
        # Background pixels (depth 0) get depth 1 so the arithmetic stays finite; they are masked.
        depth = np.asarray(depth, np.float64)[::-1]
        self.depth = np.where(depth > 0, depth, 1.0)[..., None]
        self.skin = np.asarray(skin, bool)[::-1][..., None].astype(np.float64)
        self.normals = None if normals is None else np.asarray(normals, np.float64)[::-1]
        self.height, self.width = self.color.shape[:2]
        self.tan = np.tan(np.radians(fov_y) / 2.0)
        self.aspect = self.width / self.height
        u = (np.arange(self.width) + 0.5) / self.width
        v = (np.arange(self.height) + 0.5) / self.height
        self.u, self.v = np.meshgrid(u, v)

    def is_skin(self, u, v):
        return nearest(self.skin, u, v)[..., 0] > 0.5

    def linear_depth(self, u, v):
        return nearest(self.depth, u, v)[..., 0]

    def position(self, u, v, depth):
        return np.stack([(2 * u - 1) * self.aspect * self.tan * depth, (2 * v - 1) * self.tan * depth, -depth], axis=-1)

    def uv_per_mm(self, depth):
        return np.stack([1.0 / self.aspect / (2 * depth * self.tan), 1.0 / (2 * depth * self.tan)], axis=-1)

    def mm_per_pixel(self, depth):
        return 2 * depth * self.tan / self.height

    def gl_to_image(self, array):
        return array[::-1]


def _unit(x):
    return x / np.maximum(np.linalg.norm(x, axis=-1, keepdims=True), 1e-30)


def disk(screen: Screen, tables, sss_width=1.0, max_samples=64, symmetry=4, min_cosine=0.1):
    """post_sss_disk.frag on every pixel; returns (H, W, 3), row 0 at the top."""
    u, v = screen.u, screen.v
    centre = nearest(screen.color, u, v)
    depth = screen.linear_depth(u, v)
    pc = screen.position(u, v, depth)
    radius_max = tables.radius_max * sss_width
    nc = _unit(nearest(screen.normals, u, v))
    cosine_c = np.maximum(np.abs((nc * _unit(-pc)).sum(-1)), min_cosine)
    inner = screen.mm_per_pixel(depth) / np.sqrt(np.pi * cosine_c)
    profile_u = lambda r: np.sqrt(np.clip(r / radius_max, 0, 1))  # noqa: E731
    total = table(tables.area_cdf, profile_u(inner))
    acc = total * centre
    lower = total @ tables.mixture_weights / tables.mixture_total
    annulus = np.maximum(1.0 - lower, 0.0)
    footprint = tables.footprint_radius * sss_width / inner
    radii = np.clip(np.ceil((footprint**2 - 1.0) / symmetry), 1, max(max_samples // symmetry, 1)).astype(int)
    share = annulus / (radii * symmetry)
    fx, fy = np.meshgrid(np.arange(screen.width) + 0.5, np.arange(screen.height) + 0.5)
    noise = np.mod(52.9829189 * np.mod(0.06711056 * fx + 0.00583715 * fy, 1.0), 1.0)
    rotation = 2 * np.pi / symmetry * noise
    # the tangent frame GLSL builds: t1 = N x (1, 0, 0), or N x (0, 1, 0) when N is near the x axis
    other = np.where((np.abs(nc[..., 0]) < 0.9)[..., None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    t1 = _unit(np.cross(nc, other))
    t2 = np.cross(nc, t1)
    for k in range(max(max_samples // symmetry, 1)):
        active = k < radii
        r = table(tables.inverse_cdf[:, None], lower + annulus * (k + 0.5) / radii)[..., 0] * sss_width
        pdf = table(tables.profile, profile_u(r)) @ tables.mixture_weights / tables.mixture_total
        for j in range(symmetry):
            phi = k * GOLDEN_ANGLE + rotation + j * (2 * np.pi / symmetry)
            q = pc + r[..., None] * (np.cos(phi)[..., None] * t1 + np.sin(phi)[..., None] * t2)
            behind = q[..., 2] >= 0
            z_q = np.where(behind, 1.0, -q[..., 2])
            su = 0.5 + 0.5 * q[..., 0] / (screen.aspect * screen.tan * z_q)
            sv = 0.5 + 0.5 * q[..., 1] / (screen.tan * z_q)
            inside = ~behind & (su >= 0) & (su <= 1) & (sv >= 0) & (sv <= 1)
            su, sv = np.clip(su, 0, 1), np.clip(sv, 0, 1)
            tap_ok, z, rgb = surface_tap(screen, screen.color, su, sv, radius_max)
            ok = active & inside & tap_ok
            p = screen.position(su, sv, z)
            d = np.linalg.norm(p - pc, axis=-1)
            ok &= d <= radius_max
            d = np.where(ok, d, 0.0)
            n = _unit(nearest(screen.normals, su, sv))
            cosine = np.maximum(np.abs((n * _unit(-p)).sum(-1)), min_cosine)
            plane_cosine = np.maximum(np.abs((nc * _unit(q)).sum(-1)), min_cosine)
            area = (p * p).sum(-1) / np.maximum((q * q).sum(-1), 1e-30) * plane_cosine / cosine
            w = table(tables.profile, profile_u(d)) * (share / np.maximum(pdf, 1e-30) * area)[..., None]
            w = np.where(ok[..., None], w, 0.0)
            acc += w * rgb
            total += w
    out = acc / np.maximum(total, 1e-30)
    skip = ~screen.is_skin(u, v) | (radius_max <= inner)
    out = np.where(skip[..., None], centre, out)
    return screen.gl_to_image(out)


def surface_tap(screen: Screen, color, u, v, reach):
    """common_screen_space.glsl's surface_tap: (ok, depth, rgb) at texture coordinates u, v."""
    height, width = screen.height, screen.width
    tx, ty = u * width - 0.5, v * height - 0.5
    fx, fy = tx - np.floor(tx), ty - np.floor(ty)
    bx, by = np.floor(tx).astype(int), np.floor(ty).astype(int)
    nx = np.clip(np.floor(u * width).astype(int), 0, width - 1)
    ny = np.clip(np.floor(v * height).astype(int), 0, height - 1)
    ok = screen.skin[ny, nx, 0] > 0.5
    anchor = screen.depth[ny, nx, 0]
    weight = np.zeros(u.shape)
    depth = np.zeros(u.shape)
    rgb = np.zeros(u.shape + (3,))
    for dy in (0, 1):
        for dx in (0, 1):
            x = np.clip(bx + dx, 0, width - 1)
            y = np.clip(by + dy, 0, height - 1)
            z = screen.depth[y, x, 0]
            w = (fx if dx else 1 - fx) * (fy if dy else 1 - fy)
            use = (screen.skin[y, x, 0] > 0.5) & (np.abs(z - anchor) <= reach)
            w = np.where(use, w, 0.0)
            depth += w * z
            rgb += w[..., None] * color[y, x]
            weight += w
    safe = np.where(weight > 0, weight, 1.0)
    return ok, depth / safe, rgb / safe[..., None]


def _line_cdf(tables, x, radius_max):
    n = tables.line_cdf.shape[0]
    u = np.sqrt(np.clip(x / radius_max, 0, 1))
    first = 0.5 / n
    below = table(tables.line_cdf, np.full_like(u, first)) * (u / first)[..., None]
    return np.where((u < first)[..., None], below, table(tables.line_cdf, u))


def _cell_weight(tables, d_a, d_b, length, radius_max):
    lo, hi = np.minimum(d_a, d_b), np.maximum(d_a, d_b)
    h = 1e-3 * radius_max
    narrow = hi - lo < h
    lo = np.where(narrow, np.maximum(0.5 * (lo + hi) - 0.5 * h, 0.0), lo)
    hi = np.where(narrow, lo + h, hi)
    mean = (_line_cdf(tables, hi, radius_max) - _line_cdf(tables, lo, radius_max)) / (hi - lo)[..., None]
    return length[..., None] * mean


def _separable_direction(screen: Screen, color, tables, offsets, direction, sss_width, max_stretch=10.0):
    u, v = screen.u, screen.v
    centre = bilinear(color, u, v)
    depth = screen.linear_depth(u, v)
    pc = screen.position(u, v, depth)
    radius_max = tables.radius_max * sss_width
    du, dv = direction[0] / screen.width, direction[1] / screen.height
    stretch = np.full(u.shape, 1e30)
    for s in (-1, 1):
        su, sv = u + s * du, v + s * dv
        ok = (su >= 0) & (su <= 1) & (sv >= 0) & (sv <= 1) & screen.is_skin(su, sv)
        length = np.linalg.norm(screen.position(su, sv, screen.linear_depth(su, sv)) - pc, axis=-1)
        stretch = np.where(ok, np.minimum(stretch, length / screen.mm_per_pixel(depth)), stretch)
    stretch = np.where(stretch > 1e29, 1.0, np.clip(stretch, 1.0, max_stretch))
    step = screen.uv_per_mm(depth) * np.asarray(direction)[None, None] * (sss_width / stretch)[..., None]
    total = np.zeros(centre.shape)
    acc = np.zeros(centre.shape)
    for s in (-1.0, 1.0):
        previous, previous_color = pc, centre
        open_distance = np.zeros(u.shape)
        open_length = np.zeros(u.shape)
        alive = np.ones(u.shape, bool)
        for offset in offsets:
            su, sv = u + s * offset * step[..., 0], v + s * offset * step[..., 1]
            on = (su >= 0) & (su <= 1) & (sv >= 0) & (sv <= 1)
            ok, z, rgb = surface_tap(screen, color, np.clip(su, 0, 1), np.clip(sv, 0, 1), radius_max)
            p = screen.position(su, sv, z)
            segment = np.linalg.norm(p - previous, axis=-1)
            alive &= on & ok & (segment <= radius_max)
            middle = np.linalg.norm(0.5 * (p + previous) - pc, axis=-1)
            w = _cell_weight(tables, open_distance, middle, open_length + 0.5 * segment, radius_max)
            w = np.where(alive[..., None], w, 0.0)
            acc += w * previous_color
            total += w
            open_distance = np.where(alive, middle, open_distance)
            open_length = np.where(alive, 0.5 * segment, open_length)
            previous = np.where(alive[..., None], p, previous)
            previous_color = np.where(alive[..., None], rgb, previous_color)
        last = np.linalg.norm(previous - pc, axis=-1)
        w = np.where(
            (open_length > 0)[..., None], _cell_weight(tables, open_distance, last, open_length, radius_max), 0
        )
        acc += w * previous_color
        total += w
    missing = np.maximum(2.0 - total, 0.0)
    out = (acc + missing * centre) / (total + missing)
    return np.where(screen.is_skin(u, v)[..., None], out, centre)


def separable_surface(screen: Screen, tables, taps=25, sss_width=1.0):
    """post_sss_separable.frag (SSSS_SURFACE_WEIGHTS 1), horizontal then vertical; (H, W, 3), row 0 at the top."""
    from dermis.render.passes.sss import surface_offsets

    rows = surface_offsets(tables.radius_max, taps)
    offsets = rows[taps // 2 + 1 :, 3].astype(np.float64)
    first = _separable_direction(screen, screen.color, tables, offsets, (1.0, 0.0), sss_width)
    second = _separable_direction(screen, first, tables, offsets, (0.0, 1.0), sss_width)
    return screen.gl_to_image(second)
