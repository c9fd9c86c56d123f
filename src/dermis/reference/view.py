"""The one view every reference and model image uses: an orthographic sphere filling the frame.

Axes (right-handed, world = view space): +x to the right of the image, +y up, +z towards the
camera. The camera looks along -z at a sphere of radius rho centred at the origin; the image of
``size`` x ``size`` pixels spans [-rho, rho] in x and y, so a pixel is 2 rho / size mm wide.
Pixel [j, i] (row j from the top, column i from the left) is sampled at its centre,

    x = (2 (i + 0.5) / size - 1) rho,   y = (1 - 2 (j + 0.5) / size) rho,

and sees the point with normal N = (x, y, sqrt(rho^2 - x^2 - y^2)) / rho. Pixels whose centre falls
outside the disc x^2 + y^2 < rho^2 are masked out (value 0 in every image).

Lights are directions *towards* the light. :func:`light_direction` turns the angle between the view
direction and the light into L = (sin a, 0, cos a): 0 degrees lights the sphere from the camera,
90 degrees from the right (terminator through the centre of the image), 180 from behind.

A renderer with a perspective camera reproduces this view from far away:
:func:`matching_camera` puts the camera on +z at ``distance`` sphere radii, looking at the centre
with +y up, and narrows the field of view so that the plane z = 0 spans [-rho, rho]. Every
pixel's ray then leaves the orthographic ray by at most an angle of about 1 / ``distance``
radians, so the normal it sees, and N . L, differ from :func:`sphere_view`'s by at most about
1 / ``distance`` (1e-4 at the default 10000), and the silhouette moves by about
rho / (2 ``distance``^2). Float32 shading keeps that accuracy at such distances: the depth range
is only 3 rho deep around the sphere.
"""

from __future__ import annotations

import numpy as np

from dermis.validation import RADIUS_MM, Range, count, direction, real

#: Smallest and largest image size accepted, pixels.
MINIMUM_SIZE, MAXIMUM_SIZE = 2, 4096


def check_size(size) -> int:
    """Validate an image size in pixels (an integer, 2 .. 4096)."""
    return count(size, "image size", MINIMUM_SIZE, MAXIMUM_SIZE, "pixels")


def sphere_radius(radius_mm) -> float:
    """Validate a sphere radius in mm: a real number in [1e-3, 1e4] (:data:`dermis.validation.RADIUS_MM`)."""
    return real(radius_mm, "sphere radius radius_mm", RADIUS_MM)


def sphere_view(size: int) -> tuple[np.ndarray, np.ndarray]:
    """Normals and coverage of the orthographic sphere image.

    Parameters
    ----------
    size : int
        Image width and height in pixels.

    Returns
    -------
    normals : ndarray, shape (size, size, 3), float64
        Unit surface normal seen by each pixel (zero outside the disc).
    mask : ndarray, shape (size, size), bool
        True where the pixel centre lies on the sphere.
    """
    size = check_size(size)
    coordinate = 2.0 * (np.arange(size) + 0.5) / size - 1.0
    x = coordinate[None, :]
    y = -coordinate[:, None]
    r2 = x * x + y * y
    mask = r2 < 1.0
    z = np.sqrt(np.maximum(0.0, 1.0 - r2))
    normals = np.stack(np.broadcast_arrays(x, y, z), axis=-1) * mask[..., None]
    return normals, mask


def light_direction(angle_deg: float) -> np.ndarray:
    """Unit direction towards a light at ``angle_deg`` from the view direction, in the x-z plane.

    Parameters
    ----------
    angle_deg : float
        Angle between +z (towards the camera) and the light, degrees; positive turns towards +x.

    Returns
    -------
    ndarray, shape (3,), float64
        (sin a, 0, cos a).
    """
    a = np.radians(real(angle_deg, "light angle", Range(-360.0, 360.0, "degrees")))
    return np.array([np.sin(a), 0.0, np.cos(a)])


def unit_light(light_dir) -> np.ndarray:
    """Normalise a direction towards the light, shape (3,); a zero or non-finite vector is an error."""
    return direction(light_dir, "light direction")


#: Default distance of :func:`matching_camera`, sphere radii.
MATCHING_CAMERA_DISTANCE = 10000.0


def matching_camera(radius_mm, distance: float = MATCHING_CAMERA_DISTANCE) -> dict:
    """A perspective camera that sees the sphere as :func:`sphere_view` does (see the module notes).

    Parameters
    ----------
    radius_mm : float
        Sphere radius rho, mm, > 0.
    distance : float
        Camera distance from the centre in sphere radii, > 1; the normals it sees differ from the
        orthographic view's by up to about 1 / distance.

    Returns
    -------
    dict
        ``position``, ``target``, ``up`` (mm, 3-tuples), ``fov_y`` (degrees, vertical, for a square
        image), ``near`` and ``far`` (mm, 1.5 rho in front of and behind the centre): the fields of
        :class:`dermis.render.scene.Camera`.
    """
    radius = sphere_radius(radius_mm)
    factor = real(distance, "camera distance (sphere radii)", Range(1.5, 1e6, low_open=True))
    span = factor * radius
    return {
        "position": (0.0, 0.0, span),
        "target": (0.0, 0.0, 0.0),
        "up": (0.0, 1.0, 0.0),
        "fov_y": float(np.degrees(2.0 * np.arctan(1.0 / factor))),
        "near": span - 1.5 * radius,
        "far": span + 1.5 * radius,
    }


def pixel_size_mm(radius_mm: float, size: int) -> float:
    """Width of one pixel on the image plane, 2 rho / size, mm."""
    return 2.0 * sphere_radius(radius_mm) / check_size(size)
