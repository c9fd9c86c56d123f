"""Probe lighting on a sphere against the CPU SH evaluation (dermis.sh).

The probe-sphere scene's skin sphere is lit only by the probe, whose radiance SH is the analytic
projection of an emissive sphere (dermis.sh.sh_sphere_light). Per pixel the diffuse target must
hold albedo * E(n) / pi, with E from dermis.sh.sh_irradiance (Lambert) or
dermis.sh.sh_irradiance_zonal with the skin ZH from dermis.bake.zh at the pixel's curvature
(zh_lookup filters the table like the GPU), clamped at 0 where band-2 ringing makes it negative.
Tolerance 1e-5 relative to the peak (float32).
"""

from __future__ import annotations

import numpy as np
import pytest

from dermis.bake.zh import bake_zh, zh_lookup
from dermis.profiles import profile
from dermis.render.pipeline import CONSTANT_CURVATURE_MAX, render
from dermis.render.probe import CONSTANT_ZH_TEXELS
from dermis.render.scene import load_scene
from dermis.sh import sh_irradiance, sh_irradiance_zonal, sh_sphere_light

SIZE = 96


@pytest.fixture(scope="module")
def scene():
    return load_scene("probe-sphere")


def _probe_sh(scene):
    """The probe SH computed here from the scene file's numbers."""
    emitter = [item for item in scene.objects if item.kind == "emitter"][0]
    return sh_sphere_light(np.subtract(emitter.position, scene.probe.position), emitter.shape["radius"], emitter.albedo)


@pytest.mark.parametrize("probe", ["lambert", "skin-zh"])
def test_probe_diffuse_matches_cpu_sh(renderer, scene, probe):
    deon = profile("dEon2007")
    result = render(renderer, scene, "lambert", False, probe, SIZE, deon, aovs=True)
    skin = np.abs(result.aovs["albedo"][..., 3] - 1.0) < 0.5
    assert skin.sum() > 200
    normals = result.aovs["normal"][..., :3][skin]
    sh = _probe_sh(scene)
    if probe == "lambert":
        irradiance = sh_irradiance(sh, normals)
    else:
        # Every pixel of the sphere has curvature 1/r = 0.2 / mm (per-vertex curvature is exact).
        curvature = result.aovs["normal"][..., 3][skin]
        np.testing.assert_allclose(curvature, 0.2, atol=1e-5)
        zonal = zh_lookup(bake_zh(deon, CONSTANT_ZH_TEXELS, CONSTANT_CURVATURE_MAX), 0.2, CONSTANT_CURVATURE_MAX)
        irradiance = sh_irradiance_zonal(sh, normals, zonal)
    assert irradiance.min() < 0.0, "the scene exercises the clamp of SH ringing"
    expected = result.aovs["albedo"][..., :3][skin] * np.maximum(irradiance, 0.0) / np.pi
    got = result.aovs["diffuse"][skin]
    np.testing.assert_allclose(got, expected, atol=1e-5 * expected.max())


def test_skin_zh_is_softer_than_lambert(renderer, scene):
    """Scattering lowers the SH bands 1 and 2: less contrast, more light past the terminator."""
    deon = profile("dEon2007")
    lambert = render(renderer, scene, "lambert", False, "lambert", SIZE, deon, aovs=True).aovs["diffuse"]
    skin_zh = render(renderer, scene, "lambert", False, "skin-zh", SIZE, deon, aovs=True).aovs["diffuse"]
    mask = lambert[..., 0] > 0
    assert skin_zh[mask, 0].max() < lambert[mask, 0].max()
    assert skin_zh[mask, 0].min() > lambert[mask, 0].min()


def test_probe_needs_a_probe_table(renderer):
    from dermis.errors import DermisError

    with pytest.raises(DermisError, match="no \\[probe\\]"):
        render(renderer, load_scene("sphere"), "lambert", False, "lambert", 32, profile("dEon2007"))


def test_constant_environment_gives_albedo_times_radiance(renderer, tmp_path):
    """A probe of constant radiance L (explicit coefficients, L00 = 2 sqrt(pi) L) gives E = pi L:
    a Lambertian pixel reflects albedo * L, whatever its normal; an equivalent equirect file adds
    the same again."""
    from dermis.render.scene import load_scene

    radiance = np.array([0.5, 0.4, 0.3])
    np.save(tmp_path / "sky.npy", np.broadcast_to(radiance, (32, 64, 3)).astype(np.float32))
    rows = "\n".join(
        f"  [{', '.join(str(2.0 * np.sqrt(np.pi) * v if i == 0 else 0.0) for v in radiance)}]," for i in range(9)
    )
    (tmp_path / "flat.toml").write_text(
        "[camera]\nposition = [0.0, 0.0, 60.0]\nfov_y = 20.0\n"
        "[[objects]]\nmesh = 'sphere'\nradius = 5.0\nalbedo = [0.8, 0.5, 0.4]\n"
        f"[probe]\nsh = [\n{rows}\n]\n"
    )
    scene = load_scene(tmp_path / "flat.toml")
    result = render(renderer, scene, "lambert", False, "lambert", 48, profile("dEon2007"), aovs=True)
    skin = np.abs(result.aovs["albedo"][..., 3] - 1.0) < 0.5
    np.testing.assert_allclose(
        result.aovs["diffuse"][skin], np.broadcast_to(np.array([0.8, 0.5, 0.4]) * radiance, (skin.sum(), 3)), rtol=1e-5
    )
    (tmp_path / "flat.toml").write_text((tmp_path / "flat.toml").read_text() + "environment = 'sky.npy'\n")
    doubled = render(
        renderer, load_scene(tmp_path / "flat.toml"), "lambert", False, "lambert", 48, profile("dEon2007"), aovs=True
    )
    # 5e-4: the 32 x 64 equirect projection's own quadrature error (texel-centre solid angles).
    np.testing.assert_allclose(doubled.aovs["diffuse"][skin], 2.0 * result.aovs["diffuse"][skin], rtol=5e-4)
