"""The skin kit: every texture, kernel and table for one diffusion profile, in one folder.

:func:`bake_kit` runs the steps of :data:`KIT_STEPS` in order. Each :class:`KitStep` bakes one
thing, writes it through :meth:`Kit.write` (atomic, one JSON sidecar per texture) and contributes
a section to ``README.txt`` that says how to sample what it wrote. Adding an artefact to the kit
is adding one entry to :data:`KIT_STEPS`.

The kit is deterministic: the same profile and settings give byte-identical files (no clock, no
random numbers, sorted JSON keys, shortest float32 text).

The kit is written as one unit: the steps bake into a hidden sibling of the target folder, which
then takes the target's place in one step (:func:`dermis.io.atomic.replacing_folder`), so an
interrupted or failed bake leaves the previous kit (or nothing) and never a folder that mixes two
bakes. ``SHA256SUMS`` lists every file with its SHA-256 (``sha256sum -c SHA256SUMS`` or
:func:`dermis.io.verify` checks a kit). Because the whole folder is replaced, a folder that
holds files no kit wrote is refused rather than emptied.

The ``*_metadata`` functions describe each artefact for its sidecar (what it is, axes with units,
channel meaning); ``dermis bake`` uses them too, so a texture baked alone and the kit's copy carry
the same description.
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dermis._version import dermis_version
from dermis.bake.kernel import (
    CONSTANT_SEPARABLE_SSS_FALLOFF,
    CONSTANT_SEPARABLE_SSS_STRENGTH,
    bake_kernel,
    burley_disk_samples,
    burley_disk_weights,
    kernel_from_profile,
)
from dermis.bake.penumbra import (
    CONSTANT_FACEWORKS_SHARPENING,
    DEFAULT_MAX_INVERSE_WIDTH,
    bake_penumbra,
)
from dermis.bake.preintegrated import bake_preintegrated
from dermis.bake.transmittance import DEFAULT_MAX_THICKNESS_MM, bake_transmittance
from dermis.bake.zh import bake_zh, zh_lut_metadata, zh_texture_image
from dermis.errors import DermisError
from dermis.io import find_format, sidecar_path, texture_axis, write_output
from dermis.io.atomic import folder_destination, replacing_folder
from dermis.io.float_text import float32_text
from dermis.io.manifest import MANIFEST_NAME, manifest_text, read_manifest
from dermis.profiles import Profile, save_profile
from dermis.profiles import profile as resolve_profile
from dermis.validation import largest_curvature, texel_count

#: Default size of the kit's 2-D LUTs (width along N.L, height along curvature), texels.
CONSTANT_KIT_SIZE = (256, 256)

#: Default largest curvature of the kit's LUTs, 1/mm (r >= 2 mm).
CONSTANT_KIT_KAPPA_MAX = 0.5

#: Tap counts of the kit's separable kernels: the three SeparableSSS.h ships.
KIT_KERNEL_SAMPLES = (11, 17, 25)

#: Sample counts of the kit's Burley disks: Unity HDRP's low / medium / high budgets.
KIT_DISK_SAMPLES = (20, 40, 80)

#: Values within this distance outside [0, 1] are rounding, clipped before a [0, 1] format.
_UNIT_TOLERANCE = 1e-5

#: Sidecar channel names of a kernel row.
KERNEL_CHANNELS = ["weight_r", "weight_g", "weight_b", "offset_mm"]

KERNEL_LAYOUT = (
    "row 0 is the centre tap (offset 0); rows 1..N/2 the negative offsets from the outermost "
    "inwards; rows N/2+1..N-1 the positive offsets from the innermost outwards; columns "
    "(r, g, b weight, offset in mm of skin); each weight channel sums to 1"
)

KERNEL_USAGE = (
    "out = k[0].rgb * C(uv) + sum_{i>=1} k[i].rgb * C(uv + k[i].a * step), horizontally then "
    "vertically, on linear HDR diffuse light before tone mapping; SeparableSSS.h's SSSSBlurPS uses "
    "step = sssWidth / (3 tan(fovy / 2) linearDepth) * direction * strength"
)


# --------------------------------------------------------------------------------------- metadata
def preintegrated_metadata(profile_, width: int, height: int, geometry: str, kappa_max: float) -> dict:
    """Sidecar entries of a pre-integrated LUT from :func:`dermis.bake.preintegrated.bake_preintegrated`.

    Parameters
    ----------
    profile_ : Profile
    width, height : int
        Texels along N.L (u) and curvature (v).
    geometry : str
        ``"ring"``, ``"sphere"``, ``"penner-book"`` or ``"ue4"``.
    kappa_max : float
        Curvature at the far edge of the last row, 1/mm.

    Returns
    -------
    dict
        ``texture``, ``geometry``, ``kappa_max_per_mm``, ``axes``, ``lookup``, ``profile`` (and
        ``channels`` for the grey ue4 LUT).
    """
    meta = {
        "texture": f"pre-integrated skin diffuse D(N.L, curvature), {geometry} geometry (Penner 2011)",
        "geometry": geometry,
        "kappa_max_per_mm": float(kappa_max),
        "axes": [
            texture_axis("n_dot_l", "1", 1.0 / width - 1.0, 1.0 - 1.0 / width, width, along="u"),
            texture_axis(
                "curvature",
                "1/mm",
                0.5 * kappa_max / height,
                kappa_max * (1.0 - 0.5 / height),
                height,
                along="v",
            ),
        ],
        "lookup": "u = N.L * 0.5 + 0.5, v = curvature / kappa_max (curvature = 1 / radius in 1/mm)",
        "profile": profile_,
    }
    if geometry == "ue4":
        meta["channels"] = ["ue4_transmission"]
        meta["lookup"] = (
            "u = saturate(N.L * 0.5 + 0.5), v = 1 - Opacity = curvature / kappa_max; "
            "UE4 adds LUT * SubsurfaceColor to default-lit Lambert; the value is the Rec.709 "
            "luminance of the ring LUT minus saturate(N.L)"
        )
    return meta


def penumbra_metadata(profile_, width: int, height: int, max_inverse_width: float, sharpening: float) -> dict:
    """Sidecar entries of a penumbra LUT from :func:`dermis.bake.penumbra.bake_penumbra`.

    Parameters
    ----------
    profile_ : Profile
    width, height : int
        Texels along the penumbra position p (u) and the inverse penumbra width 1/w (v).
    max_inverse_width : float
        1/w at the far edge of the last row, 1/mm.
    sharpening : float
        FaceWorks' slope multiplier of the sharpened penumbra.
    """
    return {
        "texture": "pre-integrated penumbra S(p, 1/w): the scattered shadow edge (Penner 2011, FaceWorks sharpening)",
        "max_inverse_width_per_mm": float(max_inverse_width),
        "sharpening": float(sharpening),
        "axes": [
            texture_axis("penumbra_position", "1", 0.5 / width, 1.0 - 0.5 / width, width, along="u"),
            texture_axis(
                "inverse_penumbra_width",
                "1/mm",
                0.5 * max_inverse_width / height,
                max_inverse_width * (1.0 - 0.5 / height),
                height,
                along="v",
            ),
        ],
        "lookup": (
            "u = filtered shadow value p (0 shadowed, 1 lit), v = (1 / penumbra width in mm) / "
            "max_inverse_width; the result replaces the shadow term per channel"
        ),
        "profile": profile_,
    }


def transmittance_metadata(profile_, size: int, max_thickness_mm: float) -> dict:
    """Sidecar entries of a 1-D transmittance LUT (:func:`dermis.bake.transmittance.bake_transmittance`)."""
    return {
        "texture": "transmittance T(thickness) through a slab of skin (Jimenez 2010 / Christensen & Burley 2015)",
        "max_thickness_mm": float(max_thickness_mm),
        "axes": [
            texture_axis(
                "thickness", "mm", 0.5 * max_thickness_mm / size, max_thickness_mm * (1.0 - 0.5 / size), size, along="u"
            ),
        ],
        "lookup": "u = thickness_mm / max_thickness_mm (clamped), v = 0.5; RGB = T, linear",
        "profile": profile_,
    }


def kernel_metadata(kernel: np.ndarray, method: str, parameters: dict) -> dict:
    """Sidecar entries of a separable kernel (:func:`dermis.bake.kernel.bake_kernel` and friends).

    Parameters
    ----------
    kernel : ndarray, shape (N, 4)
    method : str
        What built it, e.g. ``"Jimenez2015"`` or ``"profile"``.
    parameters : dict
        The arguments that built it (strength, falloff, profile, radius, ...).
    """
    return {
        "texture": f"separable SSS kernel, {kernel.shape[0]} taps ({method})",
        "channels": list(KERNEL_CHANNELS),
        "layout": KERNEL_LAYOUT,
        "usage": KERNEL_USAGE,
        "offset_unit": "mm of skin",
        "samples": int(kernel.shape[0]),
        "method": method,
        "parameters": parameters,
    }


def disk_metadata(profile_, count: int, what: str) -> dict:
    """Sidecar entries of a Burley disk sample set or its weights (``what``: samples / weights)."""
    if what == "samples":
        channels = ["x_mm", "y_mm", "radius_mm", "rcp_pdf_mm2"]
        meaning = (
            "radius_i = CDF^-1((i + 0.5) / count) of the widest channel, azimuth i * golden angle; "
            "rcp_pdf = A_s / R_s(radius), so sum_i R_c(radius_i) rcp_pdf_i / count estimates A_c"
        )
    else:
        channels = ["weight_r", "weight_g", "weight_b"]
        meaning = "w_ci = R_c(radius_i) rcp_pdf_i normalised so that each channel sums to 1"
    return {
        "texture": f"Burley disk {what}, {count} samples (Unity HDRP style)",
        "channels": channels,
        "meaning": meaning,
        "samples": int(count),
        "profile": profile_,
    }


# --------------------------------------------------------------------------------------- the kit
@dataclass
class Kit:
    """What the steps of a kit share: the profile, the folder, the settings, the files written.

    Attributes
    ----------
    profile : Profile
    folder : Path
    width, height : int
        Size of the 2-D LUTs, texels.
    kappa_max : float
        Largest curvature of the LUTs, 1/mm.
    written : list of Path
        Every file written so far, sidecars included, in order.
    """

    profile: Profile
    folder: Path
    width: int
    height: int
    kappa_max: float
    written: list[Path] = field(default_factory=list)

    def write(self, stem: str, array, formats, metadata: dict) -> list[Path]:
        """Write ``array`` as ``<stem><ext>`` in each of ``formats`` (format names).

        Returns the files written, sidecars included; they are appended to :attr:`written`.
        """
        paths = []
        for name in formats:
            fmt = find_format(name)
            data = clip_rounding(array) if fmt.name in ("png16", "png8") else array
            target = write_output(self.folder / f"{stem}{fmt.extension}", data, fmt.name, metadata)
            paths.append(target)
            if fmt.kind != "table":
                paths.append(sidecar_path(target))
        self.written.extend(paths)
        return paths


@dataclass(frozen=True)
class KitStep:
    """One entry of the kit: a name (for progress), a bake, and its README section.

    Attributes
    ----------
    name : str
    bake : callable
        ``bake(kit)`` writes its files through ``kit.write``.
    readme : callable
        ``readme(kit) -> str``: how to sample what the step wrote.
    """

    name: str
    bake: Callable[[Kit], object]
    readme: Callable[[Kit], str]


def clip_rounding(array) -> np.ndarray:
    """``array`` clipped to [0, 1] when it leaves that range by rounding only (else unchanged).

    Quadrature leaves values such as -1e-19 or 1 + 1e-7 where the exact result is 0 or 1; a [0, 1]
    format (PNG) would refuse them. Anything further outside is left for the writer to refuse.
    """
    data = np.asarray(array, dtype=np.float32)
    if data.min() >= -_UNIT_TOLERANCE and data.max() <= 1.0 + _UNIT_TOLERANCE:
        return np.clip(data, 0.0, 1.0)
    return data


def _preintegrated(geometry: str, stem: str, formats):
    def bake(kit: Kit):
        lut = bake_preintegrated(kit.profile, kit.width, kit.height, geometry, kit.kappa_max)
        meta = preintegrated_metadata(kit.profile, kit.width, kit.height, geometry, kit.kappa_max)
        kit.write(stem, lut, formats, meta)

    return bake


#: Sidecar note on a UE4 LUT written to an unsigned format.
UE4_CLAMP_NOTE = "negative values clamped to 0, as an unsigned texture format stores them"


def unsigned_ue4_lut(lut: np.ndarray, metadata: dict) -> tuple[np.ndarray, dict]:
    """The signed UE4 grey LUT as an unsigned texture stores it: clamped to [0, 1], and the note."""
    return np.clip(lut, 0.0, 1.0), dict(metadata, clamped=UE4_CLAMP_NOTE)


def _bake_ue4(kit: Kit):
    lut = bake_preintegrated(kit.profile, kit.width, kit.height, geometry="ue4", kappa_max=kit.kappa_max)
    meta = preintegrated_metadata(kit.profile, kit.width, kit.height, "ue4", kit.kappa_max)
    kit.write("preintegrated_ue4", lut, ["exr-half"], meta)
    clamped, clamped_meta = unsigned_ue4_lut(lut, meta)
    kit.write("preintegrated_ue4", clamped, ["png16"], clamped_meta)


def _bake_penumbra(kit: Kit):
    lut = bake_penumbra(kit.profile, kit.width, kit.height)
    meta = penumbra_metadata(
        kit.profile, kit.width, kit.height, DEFAULT_MAX_INVERSE_WIDTH, CONSTANT_FACEWORKS_SHARPENING
    )
    kit.write("penumbra", lut, ["exr-half", "png16"], meta)


def _bake_transmittance(kit: Kit):
    lut = bake_transmittance(kit.profile, kit.width, DEFAULT_MAX_THICKNESS_MM)
    meta = transmittance_metadata(kit.profile, kit.width, DEFAULT_MAX_THICKNESS_MM)
    kit.write("transmittance", lut, ["exr-half", "png16", "json"], meta)


def _bake_jimenez_kernels(kit: Kit):
    for samples in KIT_KERNEL_SAMPLES:
        kernel = bake_kernel(samples)
        parameters = {
            "strength": list(CONSTANT_SEPARABLE_SSS_STRENGTH),
            "falloff": list(CONSTANT_SEPARABLE_SSS_FALLOFF),
        }
        kit.write(
            f"kernel_jimenez2015_{samples}",
            kernel,
            ["json", "glsl", "hlsl"],
            kernel_metadata(kernel, "Jimenez2015", parameters),
        )


def _bake_profile_kernels(kit: Kit):
    for samples in KIT_KERNEL_SAMPLES:
        kernel = kernel_from_profile(kit.profile, samples)
        radius = float(np.max(np.abs(kernel[:, 3])))
        parameters = {"profile": kit.profile, "radius_mm": radius, "strength": [1.0, 1.0, 1.0]}
        kit.write(
            f"kernel_profile_{samples}",
            kernel,
            ["json", "glsl", "hlsl"],
            kernel_metadata(kernel, "profile 1-D marginal", parameters),
        )


def _bake_disks(kit: Kit):
    for count in KIT_DISK_SAMPLES:
        samples = burley_disk_samples(kit.profile, count)
        kit.write(
            f"burley_disk_{count}", samples, ["json", "glsl", "hlsl"], disk_metadata(kit.profile, count, "samples")
        )
        weights = burley_disk_weights(kit.profile, samples)
        kit.write(
            f"burley_disk_{count}_weights",
            weights,
            ["json", "glsl", "hlsl"],
            disk_metadata(kit.profile, count, "weights"),
        )


def _bake_zh(kit: Kit):
    lut = bake_zh(kit.profile, kit.height, kappa_max=kit.kappa_max)
    kit.write(
        "skin_zh",
        zh_texture_image(lut),
        ["exr-half", "png16", "ktx2-half", "dds-half"],
        zh_lut_metadata(kit.profile, kit.height, kit.kappa_max),
    )


def _bake_profile_file(kit: Kit):
    kit.written.append(save_profile(kit.profile, kit.folder / "profile.json"))


def _readme_preintegrated(kit: Kit) -> str:
    return f"""\
PRE-INTEGRATED LUTS (Penner & Borshukov 2011)
  preintegrated_ring.{{exr,png,ktx2,dds}}  main LUT: ring over the full circle, exact for a cylinder
  preintegrated_sphere.{{exr,png}}         the same integral over a sphere (energy conserving)
  Size {kit.width} x {kit.height}, RGB, linear (no tone map, no gamma); EXR/KTX2/DDS half float,
  PNG 16-bit. Texel [j, i] holds D at N.L = 2 (i + 0.5) / {kit.width} - 1 and
  curvature = {kit.kappa_max:g} (j + 0.5) / {kit.height} 1/mm (row 0 = flat skin, first row in the file).
  Sample with bilinear filtering, clamp to edge:
    GLSL: vec3 d = texture(lut, vec2(NdotL * 0.5 + 0.5, curvature / kappaMax)).rgb;
    HLSL: float3 d = lut.SampleLevel(linearClamp, float2(NdotL * 0.5 + 0.5, curvature / kappaMax), 0).rgb;
  with kappaMax = {float32_text(kit.kappa_max)} and curvature = 1 / radius in 1/mm (baked per vertex or in a
  curvature map; length(fwidth(N)) / length(fwidth(P)) works but shows triangle edges).
  d replaces saturate(N.L) in the diffuse term: diffuse = albedo * lightColour * d.
"""


def _readme_ue4(kit: Kit) -> str:
    return """\
UE4 PREINTEGRATED SKIN LUT
  preintegrated_ue4.exr  one grey channel, half float, signed: luminance of the ring LUT minus
                         saturate(N.L) (negative where curvature darkens the lit side)
  preintegrated_ue4.png  the same clamped to [0, 1], as UE4's unsigned texture stores it
  UE4 shades default-lit Lambert and adds LUT * SubsurfaceColor:
    HLSL: float t = lut.SampleLevel(linearClamp, float2(saturate(NdotL * 0.5 + 0.5), 1 - Opacity), 0).r;
  where 1 - Opacity = curvature / kappaMax.
"""


def _readme_penumbra(kit: Kit) -> str:
    return f"""\
PENUMBRA LUT (Penner & Borshukov 2011, sharpened as in NVIDIA FaceWorks)
  penumbra.{{exr,png}}  {kit.width} x {kit.height}, RGB, linear: the shadow edge after scattering.
  Texel [j, i] holds S at p = (i + 0.5) / {kit.width} and
  1/w = {DEFAULT_MAX_INVERSE_WIDTH:g} (j + 0.5) / {kit.height} 1/mm, p the filtered shadow value (0 shadowed, 1 lit),
  w the penumbra's width on the skin in mm; sharpening {CONSTANT_FACEWORKS_SHARPENING:g}.
    GLSL: vec3 shadow = texture(penumbraLut, vec2(p, (1.0 / widthMm) / {float32_text(DEFAULT_MAX_INVERSE_WIDTH)})).rgb;
  shadow replaces the scalar shadow factor of the diffuse term (keep p for specular).
"""


def _readme_transmittance(kit: Kit) -> str:
    return f"""\
TRANSMITTANCE LUT (Jimenez et al. 2010; Christensen & Burley 2015 for Burley profiles)
  transmittance.{{exr,png,json}}  {kit.width} x 1, RGB, linear: light through a slab of skin.
  Texel i holds T at thickness = {DEFAULT_MAX_THICKNESS_MM:g} (i + 0.5) / {kit.width} mm.
    GLSL: vec3 t = texture(transmittanceLut, vec2(thicknessMm / {float32_text(DEFAULT_MAX_THICKNESS_MM)}, 0.5)).rgb;
          diffuse += albedo * lightColour * t * clamp(0.3 + dot(L, -N), 0.0, 1.0);
  thicknessMm from the shadow map (light-space distance of the occluder to the shrunk receiver),
  added without the shadow term (the light arrives through the occluder).
  shaders/common_translucency.{{glsl,hlsl}} read this table: bind it as u_transmittance_lut with
  u_transmittance_max = {float32_text(DEFAULT_MAX_THICKNESS_MM)}.
"""


def _wrap(text: str) -> str:
    """A README paragraph: two-space indent, continuation lines indented further, 100 columns."""
    return textwrap.fill(text, width=100, initial_indent="  ", subsequent_indent="      ")


def _readme_kernels(kit: Kit) -> str:
    counts = ", ".join(str(n) for n in KIT_KERNEL_SAMPLES)
    return f"""\
SEPARABLE SSS KERNELS (Jimenez et al. 2015)
  kernel_jimenez2015_N.{{json,glsl,hlsl}}  N = {counts}: SeparableSSS.h's own kernel (its d'Eon
      red-channel profile, strength (0.48, 0.41, 0.28), falloff (1, 0.37, 0.3)); the same for every
      profile, equal to the presets SeparableSSS.h ships (to their 6 printed digits).
  kernel_profile_N.{{json,glsl,hlsl}}      N = {counts}: this profile's 1-D marginal (line-integrated
      profile) on the same tap layout, strength 1 (a pure blur), offsets in mm of skin.
{_wrap("Rows: " + KERNEL_LAYOUT + ".")}
{_wrap("Each pass: " + KERNEL_USAGE + ".")}
    GLSL (with kernel_jimenez2015_17.glsl pasted above; GLSL has no #include):
          vec3 sum = KERNEL_JIMENEZ2015_17[0].rgb * texture(colour, uv).rgb;
          for (int i = 1; i < KERNEL_JIMENEZ2015_17_WIDTH; ++i) {{
              vec4 k = KERNEL_JIMENEZ2015_17[i];
              sum += k.rgb * texture(colour, uv + k.a * step).rgb;
          }}
  Each .glsl/.hlsl file declares <STEM>_WIDTH, <STEM>_HEIGHT and the array <STEM> (the file stem in
  upper case).
"""


def _readme_disks(kit: Kit) -> str:
    counts = ", ".join(str(n) for n in KIT_DISK_SAMPLES)
    return f"""\
BURLEY DISK SAMPLES (Unity HDRP style, Golubev 2018)
  burley_disk_N.{{json,glsl,hlsl}}          N = {counts}: rows (x_mm, y_mm, radius_mm, rcp_pdf_mm2);
      radii from the inverse CDF of the widest channel at u = (i + 0.5) / N, azimuth i * golden angle.
  burley_disk_N_weights.{{json,glsl,hlsl}}  per-channel weights R_c(r) * rcp_pdf, each channel summing to 1.
  One-pass blur over the screen: out = sum_i w_i * C(uv + R * (x_i, y_i) * uvPerMm), with R a
  per-pixel rotation (let TAA average it: banding becomes noise) and, for a perspective projection
  P and view-space depth z, uvPerMm = 0.5 * (P[0][0], P[1][1]) * worldUnitsPerMm / z.
"""


def _readme_zh(kit: Kit) -> str:
    return f"""\
SKIN UNDER SH PROBES (zonal harmonics per curvature; Neubelt & Pettineo 2013)
  skin_zh.{{exr,png,ktx2,dds}}  {kit.height} x 3 texels, RGB, linear: texel (row l, col i) = z_l / z_l(Lambert),
      the skin's diffuse transfer in band l at curvature {kit.kappa_max:g} (i + 0.5) / {kit.height} 1/mm (exact
      sphere band factors; 1 = Lambert). Row l = band l, first row in the file at v = 0.
  With common_sh.glsl (or hlsl/common_sh.hlsl) and the probe's radiance SH sh[9]:
    GLSL: vec3 zh0, zh1, zh2;
          sh_skin_zh_fetch(skinZh, curvature, {kit.kappa_max:g}, zh0, zh1, zh2);
          vec3 irradiance = sh_irradiance_skin_zh(N, sh, zh0, zh1, zh2);
  in place of sh_irradiance_lambert(N, sh); diffuse = albedo * irradiance / pi.
"""


#: Shading functions copied into the kit's shaders/ folder, as self-contained GLSL and HLSL.
KIT_SHADER_FUNCTIONS = (
    "surface_lambert",
    "surface_ue4_preintegrated",
    "surface_preintegrated",
    "surface_preintegrated_normal_blur",
    "common_specular",
    "common_translucency",
    "common_sh",
)

#: Options the kit's copies are assembled with (none: every shader reads the kit's own layouts,
#: e.g. transmittance.* at texel centres, u = thickness / max).
KIT_SHADER_DEFINES: dict[str, dict] = {}


def _bake_shaders(kit: Kit):
    from dermis.io.atomic import atomic_write_text
    from dermis.shaders.source import assemble, assemble_hlsl

    folder = kit.folder / "shaders"
    (folder / "hlsl").mkdir(parents=True, exist_ok=True)
    for stem in KIT_SHADER_FUNCTIONS:
        defines = KIT_SHADER_DEFINES.get(stem)
        glsl = assemble(f"{stem}.glsl", target="330", defines=defines).split("\n", 1)[1]  # no #version: it is pasted
        kit.written.append(atomic_write_text(folder / f"{stem}.glsl", glsl))
        hlsl = assemble_hlsl(f"{stem}.hlsl", defines=defines)
        kit.written.append(atomic_write_text(folder / "hlsl" / f"{stem}.hlsl", hlsl))
    kit.written.append(
        atomic_write_text(folder / "post_sss_separable.frag", assemble("post_sss_separable.frag", target="330"))
    )


def _readme_shaders(kit: Kit) -> str:
    names = "\n".join(f"  shaders/{stem}.glsl, shaders/hlsl/{stem}.hlsl" for stem in KIT_SHADER_FUNCTIONS)
    return f"""\
SHADER FUNCTIONS (GLSL 330 core / ES 3.00 subset, and HLSL)
{names}
  shaders/post_sss_separable.frag  the separable SSS blur pass (Jimenez et al. 2015), GLSL 330 core
  Each file is self-contained (its includes resolved) and opens with what it provides, its inputs
  (linear colour, mm, 1/mm) and its sources. Every shading model has the same entry point,
  vec3 skin_diffuse(SkinSurface s, SkinLight l), so switching models swaps a file. The LUTs, the
  transmittance table and the kernels above are the data these functions sample; their uniforms and
  samplers are declared at the top of each file.
"""


def _readme_profile(kit: Kit) -> str:
    return """\
PROFILE
  profile.json  the diffusion profile of this kit; dermis.profile("profile.json") loads it.
"""


#: The kit, step by step (extend by appending a :class:`KitStep`).
KIT_STEPS: tuple[KitStep, ...] = (
    KitStep(
        "pre-integrated LUT, ring",
        _preintegrated("ring", "preintegrated_ring", ["exr-half", "png16", "ktx2-half", "dds-half"]),
        _readme_preintegrated,
    ),
    KitStep(
        "pre-integrated LUT, sphere",
        _preintegrated("sphere", "preintegrated_sphere", ["exr-half", "png16"]),
        lambda kit: "",
    ),
    KitStep("UE4 grey LUT", _bake_ue4, _readme_ue4),
    KitStep("penumbra LUT", _bake_penumbra, _readme_penumbra),
    KitStep("transmittance LUT", _bake_transmittance, _readme_transmittance),
    KitStep("separable kernels (Jimenez 2015)", _bake_jimenez_kernels, _readme_kernels),
    KitStep("separable kernels (profile)", _bake_profile_kernels, lambda kit: ""),
    KitStep("Burley disk samples", _bake_disks, _readme_disks),
    KitStep("skin ZH transfer for SH probes", _bake_zh, _readme_zh),
    KitStep("shader functions", _bake_shaders, _readme_shaders),
    KitStep("profile file", _bake_profile_file, _readme_profile),
)


def _readme(kit: Kit, steps) -> str:
    name = kit.profile.name or kit.profile.kind
    head = f"""\
dermis {dermis_version()} skin kit for profile "{name}" ({kit.profile.kind})

Conventions: distances in mm, curvature in 1/mm (a sphere of radius r has curvature 1/r); every
texture holds linear values (decode nothing; do not tone map); texel (row, col) has its centre at
u = (col + 0.5) / width, v = (row + 0.5) / height, row 0 being the first row in the file (upload
rows in stored order). Each texture has a sidecar <file>.json with its axes, units, channels,
encoding and value range; the .json tables hold the same description and the numbers.

"""
    sections = [section(kit) for section in (step.readme for step in steps)]
    names = sorted([path.relative_to(kit.folder).as_posix() for path in kit.written] + ["README.txt"])
    files = "\n".join(f"  {name}" for name in names)
    check = (
        f"  {MANIFEST_NAME}  the SHA-256 of every file above; check the kit with sha256sum -c {MANIFEST_NAME}\n"
        "  (dermis.io.verify(folder) also checks each texture against its sidecar)\n"
    )
    return head + "\n".join(s for s in sections if s) + f"\nFILES\n{files}\n{check}"


def _check_settings(size, kappa_max) -> tuple[int, int, float]:
    """Validate the kit's size and curvature before anything is created."""
    try:
        width, height = (int(v) for v in size)
    except (TypeError, ValueError):
        raise DermisError(f"kit size must be (width, height) in texels, got {size!r}") from None
    return texel_count(width, "kit width"), texel_count(height, "kit height"), largest_curvature(kappa_max)


#: First line of every kit README (how an older kit without SHA256SUMS is recognised).
_README_HEAD = re.compile(r"dermis \S+ skin kit for profile ")


def _kit_files(folder: Path) -> set[str] | None:
    """Files (relative paths, or bare names for kits older than SHA256SUMS) a kit in ``folder``
    wrote; None when the folder holds no dermis kit."""
    listed = read_manifest(folder)
    if listed is not None:
        return set(listed) | {MANIFEST_NAME}
    readme = folder / "README.txt"
    try:
        text = readme.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return None
    if not _README_HEAD.match(text):
        return None
    section = text.partition("\nFILES\n")[2]
    return {line.split()[0] for line in section.splitlines() if line.startswith("  ") and line.strip()}


def _prepare_folder(out_dir) -> Path:
    """Check that the kit may take the place of ``out_dir``; create its parents. Returns the folder.

    Raises
    ------
    DermisError
        If ``out_dir`` is a file, or an existing folder holds files that no dermis kit wrote.
    """
    folder = Path(out_dir)
    if folder.exists() and not folder.is_dir():
        raise DermisError(f"cannot write the kit into {folder}: it is a file, not a folder")
    try:
        folder.absolute().parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise DermisError(f"cannot create the kit folder {folder}: {error.strerror}") from None
    real = folder_destination(folder)
    if real.is_dir():
        present = sorted(p.relative_to(real).as_posix() for p in real.rglob("*") if not p.is_dir())
        known = _kit_files(real) if present else set()
        foreign = [name for name in present if known is None or (name not in known and Path(name).name not in known)]
        if foreign:
            shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
            raise DermisError(
                f"{folder} holds files that are not part of a dermis kit ({shown}); a kit replaces its whole "
                "folder, so move them or choose another folder"
            )
    return folder


def bake_kit(
    profile,
    out_dir,
    progress: Callable[[str, int, int], object] | None = None,
    *,
    size=CONSTANT_KIT_SIZE,
    kappa_max: float = CONSTANT_KIT_KAPPA_MAX,
    steps: tuple[KitStep, ...] = KIT_STEPS,
) -> list[Path]:
    """Bake every texture, kernel and table of one profile into ``out_dir``.

    Parameters
    ----------
    profile : Profile or str
        The diffusion profile, a registered name or a profile file.
    out_dir : str or Path
        The kit's folder; created (with its parents) if missing. An existing kit there is replaced
        as a whole, in one step, when the new one is complete; a folder holding other files is
        refused.
    progress : callable, optional
        ``progress(step_name, completed, total)``, called before each step and once at the end
        with ``completed == total``.
    size : (int, int)
        Width (along N.L) and height (along curvature) of the 2-D LUTs, texels, 1..8192.
    kappa_max : float
        Largest curvature of the LUTs, 1/mm.
    steps : tuple of KitStep
        What to bake; :data:`KIT_STEPS` by default.

    Returns
    -------
    list of Path
        Every file written, sidecars and ``README.txt`` included, in the order written.

    Raises
    ------
    DermisError
        Unknown profile, bad size or curvature, or a folder that cannot be created or written, or
        that holds files no kit wrote.
    """
    profile_ = resolve_profile(profile)
    width, height, kappa_max = _check_settings(size, kappa_max)
    folder = _prepare_folder(out_dir)
    total = len(steps)
    with replacing_folder(folder) as building:
        kit = Kit(profile_, building, width, height, kappa_max)
        for index, step in enumerate(steps):
            if progress is not None:
                progress(step.name, index, total)
            step.bake(kit)
        kit.written.append(save_readme(kit, steps))
        kit.written.append(save_manifest(kit))
        written = [folder / path.relative_to(building) for path in kit.written]
    if progress is not None:
        progress("done", total, total)
    return written


def save_readme(kit: Kit, steps) -> Path:
    """Write ``README.txt`` (atomically) describing what ``steps`` wrote into the kit's folder."""
    from dermis.io.atomic import atomic_write_text

    return atomic_write_text(kit.folder / "README.txt", _readme(kit, steps))


def save_manifest(kit: Kit) -> Path:
    """Write ``SHA256SUMS`` (atomically): the SHA-256 of every file in :attr:`Kit.written`."""
    from dermis.io.atomic import atomic_write_text

    return atomic_write_text(kit.folder / MANIFEST_NAME, manifest_text(kit.folder, kit.written))
