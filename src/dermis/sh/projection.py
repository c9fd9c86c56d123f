"""Project environment maps (equirectangular or cube) onto band-2 real SH.

Scene axes: +Y is up (as in OpenGL and most engines).

**Equirectangular (latitude-longitude) images**, shape (H, W, 3), row 0 at the top: texel (j, i)
covers polar angle theta (from +Y) in [j pi / H, (j + 1) pi / H] and azimuth phi in
[2 pi i / W, 2 pi (i + 1) / W], with direction d = (-sin(theta) sin(phi), cos(theta),
sin(theta) cos(phi)). So v = 0 is +Y (up), v = 1 is -Y, the image centre (u = 0.5) looks down -Z,
u = 0.75 is +X and u = 0 (the left and right edges) is +Z: the panorama as seen from inside, with
+X to the right of -Z.

**Cubemaps**, shape (6, N, N, 3): faces in OpenGL order +X, -X, +Y, -Y, +Z, -Z
(GL_TEXTURE_CUBE_MAP_POSITIVE_X + face) with OpenGL's orientation (OpenGL 4.6 core specification,
table 8.19): row r, column c of a face is texture coordinate s = (c + 0.5) / N, t = (r + 0.5) / N,
i.e. rows in the order glTexImage2D uploads them (row 0 first, at t = 0).

Each texel's value counts as the radiance over the texel's exact solid angle:
equirect (2 pi / W)(cos(theta_0) - cos(theta_1)) (the theta band integrated exactly, not the
sin(theta) midpoint rule), cube from the corner formula A(x, y) = atan2(x y, sqrt(x^2 + y^2 + 1))
(both sum to 4 pi to rounding). The SH basis is evaluated at the texel centre; summing over phi at
uniform centres is exact for band 2 when W >= 5, so the only quadrature error of a smooth
environment is the midpoint rule in theta, O(1 / H^2): a band-limited environment with
coefficients of order 1, sampled at the texel centres, comes back to about 1e-3 at H = 64 and 6e-5
at H = 256, four times better per doubling of H (``tests/sh/test_projection.py``).

``quadrature="band-limited"`` removes that error. Projection integrates products of two band-2
functions, which are band-4 functions, so weights that integrate every band <= 4 function exactly
recover a band-limited environment to rounding (1e-13) and give a constant one exactly zero
coefficients above band 0. Equirect (H >= 5): each row's weight is its exact solid angle times
(1 + p(cos(theta))), p the polynomial of degree 4 closest to 0 (in the solid-angle-weighted norm)
that makes the rows integrate P_0..P_4 of cos(theta) exactly (the phi sum does the rest); the
correction is 9e-5 relative at H = 256. Cube (N >= 3): the texel set has the cube's symmetry, so
only two band <= 4 integrals are not zero by symmetry, those of 1 and x^4 + y^4 + z^4 (4 pi and
12 pi / 5); the weights are the solid angles times (1 + a + b (x^4 + y^4 + z^4)), a and b the
smallest such that both come out exact (1.4e-3 relative at N = 32).

References
----------
.. [1] Ramamoorthi, R., Hanrahan, P. (2001). An efficient representation for irradiance environment
   maps. SIGGRAPH 2001: L_lm = Int L Y_lm dw, done as a sum over texels weighted by solid angle.
.. [2] Segal, M., Akeley, K. (2019). The OpenGL Graphics System: A Specification, version 4.6
   (core profile), section 8.13, table 8.19 (cube map face selection and orientation).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dermis.errors import DermisError
from dermis.sh.basis import as_coefficients, sh_basis, sh_evaluate
from dermis.validation import RADIANCE, choice, count, describe, reals

#: Cube faces in OpenGL order (GL_TEXTURE_CUBE_MAP_POSITIVE_X + index).
DATA_CUBE_FACES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")


#: Largest side of an environment map, texels (an equirect of 16384 x 32768 is 2^29 texels).
MAXIMUM_SIDE = 32768


def _side(value, what: str, low: int = 1) -> int:
    return count(value, what, low, MAXIMUM_SIDE, "texels")


def equirect_directions(height: int, width: int) -> np.ndarray:
    """Unit directions of the texel centres of an equirect image, shape (height, width, 3)."""
    height, width = _side(height, "height"), _side(width, "width")
    theta = np.pi * (np.arange(height) + 0.5) / height
    phi = 2.0 * np.pi * (np.arange(width) + 0.5) / width
    sin_theta = np.sin(theta)[:, None]
    return np.stack(
        [
            -sin_theta * np.sin(phi)[None, :],
            np.broadcast_to(np.cos(theta)[:, None], (height, width)),
            sin_theta * np.cos(phi)[None, :],
        ],
        axis=-1,
    )


def equirect_solid_angles(height: int, width: int) -> np.ndarray:
    """Exact solid angle of each equirect texel, sr, shape (height, width).

    (2 pi / W)(cos(theta_0) - cos(theta_1)), written as 2 sin(mid) sin(half width) so that thin
    bands near the poles keep full precision.
    """
    height, width = _side(height, "height"), _side(width, "width")
    edges = np.pi * np.arange(height + 1) / height
    mid = 0.5 * (edges[1:] + edges[:-1])
    half = 0.5 * (edges[1:] - edges[:-1])
    band = 2.0 * np.sin(mid) * np.sin(half) * (2.0 * np.pi / width)
    return np.broadcast_to(band[:, None], (height, width))


def equirect_band_limited_weights(height: int, width: int) -> np.ndarray:
    """Equirect texel weights exact for band-limited (band <= 2) projection, sr, shape (H, W).

    The exact band solid angles with a minimal correction (see the module notes) so that the rows
    integrate the Legendre polynomials P_0..P_4 of cos(theta) exactly (to 2, 0, 0, 0, 0).
    """
    height = _side(height, "height (band-limited weights need an equirect of at least 5 rows)", 5)
    width = _side(width, "width")
    band = equirect_solid_angles(height, 1)[:, 0] / (2.0 * np.pi)  # cos(theta_0) - cos(theta_1)
    t = np.cos(np.pi * (np.arange(height) + 0.5) / height)
    legendre = np.polynomial.legendre.legvander(t, 4)  # (H, 5): P_0..P_4 at the row centres
    moments = np.array([2.0, 0.0, 0.0, 0.0, 0.0])
    gram = legendre.T @ (band[:, None] * legendre)
    correction = legendre @ np.linalg.solve(gram, moments - legendre.T @ band)
    weights = band * (1.0 + correction) * (2.0 * np.pi / width)
    return np.broadcast_to(weights[:, None], (height, width))


def cubemap_band_limited_weights(size: int) -> np.ndarray:
    """Cube texel weights exact for band-limited (band <= 2) projection, sr, shape (6, N, N).

    The exact solid angles times (1 + a + b (x^4 + y^4 + z^4)) at the texel centres, with the
    smallest (a, b) that integrate 1 and x^4 + y^4 + z^4 exactly (see the module notes).
    """
    size = _side(size, "cube face size (band-limited weights need faces of at least 3 x 3 texels)", 3)
    omega = cubemap_solid_angles(size).reshape(-1)
    quartic = np.sum(cubemap_directions(size) ** 4, axis=-1).reshape(-1)
    basis = np.stack([np.ones_like(quartic), quartic], axis=-1)
    moments = np.array([4.0 * np.pi, 12.0 * np.pi / 5.0])  # Int 1 dw, Int (x^4 + y^4 + z^4) dw
    gram = basis.T @ (omega[:, None] * basis)
    correction = basis @ np.linalg.solve(gram, moments - basis.T @ omega)
    return (omega * (1.0 + correction)).reshape(6, size, size)


def _face_coordinates(size: int) -> np.ndarray:
    """Texel-centre coordinates in [-1, 1] of a face of ``size`` texels, shape (size,)."""
    return 2.0 * (np.arange(size) + 0.5) / size - 1.0


def cubemap_directions(size: int) -> np.ndarray:
    """Unit directions of cube texel centres, shape (6, size, size, 3), OpenGL faces and rows.

    With a = 2 s - 1 (columns) and b = 2 t - 1 (rows), the OpenGL table gives the unnormalised
    directions +X: (1, -b, -a), -X: (-1, -b, a), +Y: (a, 1, b), -Y: (a, -1, -b), +Z: (a, -b, 1),
    -Z: (-a, -b, -1).
    """
    size = _side(size, "cube face size")
    a = np.broadcast_to(_face_coordinates(size)[None, :], (size, size))
    b = np.broadcast_to(_face_coordinates(size)[:, None], (size, size))
    one = np.ones((size, size))
    faces = [
        (one, -b, -a),
        (-one, -b, a),
        (a, one, b),
        (a, -one, -b),
        (a, -b, one),
        (-a, -b, -one),
    ]
    directions = np.stack([np.stack(face, axis=-1) for face in faces])
    return directions / np.linalg.norm(directions, axis=-1, keepdims=True)


def cubemap_solid_angles(size: int) -> np.ndarray:
    """Exact solid angle of each cube texel, sr, shape (6, size, size); the total is 4 pi.

    The solid angle of the face rectangle from the centre to (x, y) at unit distance is
    A(x, y) = atan2(x y, sqrt(x^2 + y^2 + 1)); a texel is A at its four corners with signs.
    """
    size = _side(size, "cube face size")
    edges = 2.0 * np.arange(size + 1) / size - 1.0
    x, y = np.meshgrid(edges, edges, indexing="xy")
    corner = np.arctan2(x * y, np.sqrt(x * x + y * y + 1.0))
    texel = corner[1:, 1:] - corner[:-1, 1:] - corner[1:, :-1] + corner[:-1, :-1]
    return np.broadcast_to(texel, (6, size, size))


def _as_radiance(env) -> np.ndarray:
    """Environment as float64 with RGB last: (..., 3); a single channel is repeated, alpha dropped."""
    env = reals(env, "the environment map", min_size=0)
    if env.ndim not in (2, 3, 4):
        raise DermisError(
            f"an environment must be an equirect image (H, W, 3) or a cubemap (6, N, N, 3), got shape {env.shape}"
        )
    if env.ndim in (2, 3) and (env.ndim == 2 or env.shape[-1] not in (1, 3, 4)):
        env = env[..., None]
    if env.shape[-1] == 1:
        env = np.repeat(env, 3, axis=-1)
    elif env.shape[-1] == 4:
        env = env[..., :3]
    if env.size and not np.all(RADIANCE.contains(env)):
        raise DermisError(f"the environment map's texels must lie in {RADIANCE} (linear radiance)")
    return env


#: Texel weightings :func:`sh_project` offers.
QUADRATURES = ("solid-angle", "band-limited")


def sh_project(env, quadrature: str = "solid-angle") -> np.ndarray:
    """Radiance SH coefficients of an environment map (see the module notes for the axes).

    Parameters
    ----------
    env : array_like or path
        An equirect image (H, W, 3) with W >= 5, a cubemap (6, N, N, 3) in OpenGL face order, or a
        path to an ``.exr``, ``.hdr`` or ``.npy`` file holding one (read with
        :func:`dermis.sh.environment.read_environment`). Linear radiance; one channel is repeated
        to RGB and a fourth (alpha) channel is ignored.
    quadrature : {"solid-angle", "band-limited"}
        Texel weights: the exact solid angles (default), or weights exact for band-limited
        environments (:func:`equirect_band_limited_weights`, H >= 5;
        :func:`cubemap_band_limited_weights`, N >= 3).

    Returns
    -------
    ndarray, shape (9, 3)
        L_lm = sum over texels of L(texel) Y_lm(centre) solid_angle(texel), float64, in the units
        of ``env``; order and signs as in :mod:`dermis.sh.basis`.

    Examples
    --------
    >>> import numpy as np
    >>> sh_project(np.ones((64, 128, 3)))[0].round(6).tolist()  # 2 sqrt(pi)
    [3.544908, 3.544908, 3.544908]
    """
    if isinstance(env, (str, Path)):
        from dermis.sh.environment import read_environment

        env = read_environment(env)
    quadrature = choice(quadrature, "quadrature", QUADRATURES)
    if env is None or isinstance(env, (bytes, dict)):
        raise DermisError(f"an environment is an image array or a file path, got {describe(env)}")
    env = _as_radiance(env)
    if env.ndim == 4 and env.shape[0] == 6 and env.shape[1] == env.shape[2] and env.shape[1] >= 1:
        size = env.shape[1]
        directions = cubemap_directions(size)
        if quadrature == "band-limited":
            weights = cubemap_band_limited_weights(size)
        else:
            weights = cubemap_solid_angles(size)
    elif env.ndim == 3 and env.shape[1] >= 5 and env.shape[0] >= 1 and env.shape[-1] == 3:
        height, width = env.shape[:2]
        directions = equirect_directions(height, width)
        if quadrature == "band-limited":
            weights = equirect_band_limited_weights(height, width)
        else:
            weights = equirect_solid_angles(height, width)
    else:
        raise DermisError(
            f"an environment must be an equirect image (H, W, 3) with H >= 1 and W >= 5 or a cubemap "
            f"(6, N, N, 3) with N >= 1, got shape {env.shape}"
        )
    basis = sh_basis(directions.reshape(-1, 3))  # (texels, 9)
    weighted = env.reshape(-1, 3) * weights.reshape(-1, 1)
    coefficients = basis.T @ weighted
    if not np.all(np.isfinite(coefficients)):
        raise DermisError("the environment map's radiance is too large to project: scale it down")
    return coefficients


def sh_render_equirect(sh, height: int, width: int) -> np.ndarray:
    """Radiance of SH coefficients at the texel centres of an equirect image, shape (H, W, 3)."""
    sh = as_coefficients(sh)
    return sh_evaluate(sh, equirect_directions(height, width))


def sh_render_cubemap(sh, size: int) -> np.ndarray:
    """Radiance of SH coefficients at the texel centres of a cubemap, shape (6, size, size, 3)."""
    sh = as_coefficients(sh)
    return sh_evaluate(sh, cubemap_directions(size))
