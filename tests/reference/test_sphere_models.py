"""Sphere view, model images and the error table."""

import numpy as np
import pytest

from dermis.errors import DermisError
from dermis.reference.ground_truth import (
    diffusion_image,
    diffusion_probe_image,
    diffusion_sh_image,
    reference_image,
)
from dermis.reference.models import (
    MODELS,
    SphereModels,
    model_image,
    sample_bilinear,
)
from dermis.reference.tables import ROW_KEYS, error_table
from dermis.reference.view import light_direction, sphere_view


def test_view_axes_and_mask():
    normals, mask = sphere_view(64)
    assert normals.shape == (64, 64, 3) and mask.shape == (64, 64)
    assert np.allclose(np.linalg.norm(normals[mask], axis=-1), 1.0)
    assert abs(mask.sum() - np.pi / 4.0 * 64 * 64) < 64  # disc area in pixels, up to its rim
    assert normals[1, 32, 1] > 0.9  # row 0 is the top: +y
    assert normals[32, 62, 0] > 0.9  # last column: +x
    assert np.all(normals[mask][:, 2] > 0.0)  # +z towards the camera
    assert light_direction(90.0) == pytest.approx([1.0, 0.0, 0.0], abs=1e-15)
    assert light_direction(0.0) == pytest.approx([0.0, 0.0, 1.0])


def test_sample_bilinear_like_a_gpu():
    texture = np.arange(12, dtype=np.float64).reshape(3, 4, 1)
    # Texel centres return the texel; half way between two centres the mean; outside: clamp.
    assert sample_bilinear(texture, 1.5 / 4, 0.5 / 3)[0] == pytest.approx(1.0)
    assert sample_bilinear(texture, 2.0 / 4, 0.5 / 3)[0] == pytest.approx(1.5)
    assert sample_bilinear(texture, 1.5 / 4, 1.0 / 3)[0] == pytest.approx(3.0)
    assert sample_bilinear(texture, -1.0, 2.0)[0] == pytest.approx(8.0)


def test_lambert_model_is_saturated_n_dot_l():
    light = light_direction(60.0)
    image = model_image("lambert", "dEon2007", 10.0, light, 32)
    normals, mask = sphere_view(32)
    expected = np.maximum(normals @ light, 0.0)[..., None] * mask[..., None]
    assert np.allclose(image, np.repeat(expected, 3, axis=-1), atol=1e-7)


def test_sphere_lut_model_matches_the_diffusion_answer():
    # Two independent integrators of the same sphere; the LUT adds bilinear filtering and the
    # clamp to texel centres (N.L = 1 reads 1 - 1/256: about 0.004 at most for blue).
    light = light_direction(70.0)
    models = SphereModels("dEon2007", lut_size=256)
    for radius in (3.0, 20.0):
        truth = diffusion_image("dEon2007", radius, light, 48)
        error = np.abs(models.image("preintegrated_sphere", radius, light, 48) - truth)
        assert error.max() < 5e-3
        assert np.sqrt(np.mean(error**2)) < 5e-4


def test_sh_models_against_the_exact_probe_answer():
    light = light_direction(30.0)
    radius = 4.0
    models = SphereModels("dEon2007", zh_width=256)
    truth = diffusion_sh_image("dEon2007", radius, light, 32)
    # The skin ZH LUT of the sphere geometry is the same band factors, read through a LUT.
    assert np.max(np.abs(models.image("sh_skin_zh", radius, light, 32) - truth)) < 1e-4
    # Lambert SH (dermis.sh) equals the Legendre form of the ground truth with s_l = 1.
    flat = diffusion_sh_image("dEon2007", radius, light, 32, band_factors=np.ones((3, 3)))
    assert np.allclose(models.image("sh_lambert", radius, light, 32), flat, atol=1e-6)


def test_general_probe_answer_matches_the_directional_form():
    from dermis.sh.lights import sh_directional_light

    light = light_direction(110.0)
    general = diffusion_probe_image("burley-hdrp", 3.0, sh_directional_light(light), 24)
    zonal = diffusion_sh_image("burley-hdrp", 3.0, light, 24)
    assert np.allclose(general, zonal, atol=1e-6)


def test_every_model_renders():
    light = light_direction(45.0)
    models = SphereModels("burley-hdrp", lut_size=16, zh_width=16)
    _, mask = sphere_view(16)
    for name in MODELS:
        if name == "sh_skin_zh_ring":
            continue  # the ring ZH bake is slow; the table test covers the sphere method
        image = models.image(name, 8.0, light, 16)
        assert image.shape == (16, 16, 3) and image.dtype == np.float32
        assert np.all(image[~mask] == 0.0) and np.all(np.isfinite(image))
        assert image[mask].max() > 0.5


def test_error_table_shape_keys_and_progress():
    calls = []
    rows = error_table(
        "dEon2007",
        radii=(3.0, 30.0),
        light_angles_deg=(0.0, 90.0),
        size=16,
        models=("lambert", "preintegrated_sphere", "sh_lambert"),
        references=("diffusion", "random_walk"),
        photons=2000,
        lut_size=128,
        progress=lambda step, total: calls.append((step, total)),
    )
    # Directional models against both references, the SH model against diffusion only.
    assert len(rows) == 2 * 2 * (2 + 2 + 1)
    assert all(tuple(row) == ROW_KEYS for row in rows)
    assert calls[-1][0] == calls[-1][1] == len(calls)
    sphere = [row for row in rows if row["model"] == "preintegrated_sphere" and row["reference"] == "diffusion"]
    lambert = [row for row in rows if row["model"] == "lambert" and row["reference"] == "diffusion"]
    assert all(row["rmse"] < 3e-3 for row in sphere)
    assert max(row["rmse"] for row in lambert) > 10 * max(row["rmse"] for row in sphere)
    walk = [row for row in rows if row["reference"] == "random_walk"]
    assert all(row["reference_noise"] > 0 for row in walk)
    assert {row["light"] for row in rows if row["model"] == "sh_lambert"} == {"sh"}


def test_reference_image_and_errors():
    light = light_direction(0.0)
    assert reference_image("dEon2007", 5.0, light, 16).shape == (16, 16, 3)
    with pytest.raises(DermisError):
        reference_image("dEon2007", 5.0, light, 16, reference="raytrace")
    with pytest.raises(DermisError):
        reference_image("dEon2007", 5.0, light, 16, reference="random_walk", light="sh")
    with pytest.raises(DermisError):
        model_image("phong", "dEon2007", 5.0, light, 16)
    with pytest.raises(DermisError):
        model_image("lambert", "dEon2007", 5.0, [0.0, 0.0, 0.0], 16)
    with pytest.raises(DermisError):
        model_image("lambert", "dEon2007", 5.0, light, 1)
    with pytest.raises(DermisError):
        error_table("dEon2007", radii=(-2.0,), size=16)


def test_sh_models_take_a_general_probe():
    from dermis.sh.lights import sh_directional_light

    probe = 0.6 * sh_directional_light(light_direction(20.0)) + 0.4 * sh_directional_light(light_direction(-100.0))
    models = SphereModels("burley-hdrp", zh_width=256)
    truth = diffusion_probe_image("burley-hdrp", 6.0, probe, 24)
    image = models.image("sh_skin_zh", 6.0, light_direction(0.0), 24, sh=probe)
    assert np.max(np.abs(image - truth)) < 1e-4
    assert np.max(np.abs(models.image("sh_lambert", 6.0, light_direction(0.0), 24, sh=probe) - truth)) > 1e-3


def test_ue4_model_adds_a_grey_wrap_times_subsurface_colour():
    light = light_direction(100.0)
    lambert = model_image("lambert", "dEon2007", 3.0, light, 32, lut_size=64)
    grey = model_image("ue4_preintegrated", "dEon2007", 3.0, light, 32, lut_size=64) - lambert
    tinted = (
        model_image("ue4_preintegrated", "dEon2007", 3.0, light, 32, lut_size=64, subsurface_color=(1.0, 0.5, 0.0))
        - lambert
    )
    assert grey.min() >= 0.0  # an unsigned texture only adds light
    assert np.allclose(grey[..., 0], grey[..., 1]) and np.allclose(grey[..., 0], grey[..., 2])
    shadow = (lambert[..., 0] == 0) & sphere_view(32)[1]
    assert grey[shadow][:, 0].max() > 0.02
    assert np.allclose(tinted, grey * np.array([1.0, 0.5, 0.0]), atol=1e-6)
