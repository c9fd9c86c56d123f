// common_surface.glsl: the surface and light records every skin shading model receives.
//
// Provides: struct SkinSurface, struct SkinLight, PI, saturate().
// Every surface_*.glsl file implements the same entry point
//     vec3 skin_diffuse(SkinSurface s, SkinLight l);
// so that switching the shading model swaps a file, never a code path.
//
// Conventions (all linear, before tone mapping; distances in mm, curvature in 1/mm):
// - SkinLight.radiance is the light's colour scaled so that a white Lambertian surface facing it
//   reflects exactly that colour (pi folded into the light, as for punctual lights in UE4 and
//   Filament). It already contains distance and cone attenuation, not the shadow.
// - SkinLight.shadow is the light's visibility in [0, 1] (1 = lit); SkinLight.diffuse_shadow is
//   the shadow of the diffuse term per channel: the visibility after Penner's penumbra
//   scattering where the renderer applies it (common_shadow.glsl), vec3(shadow) elsewhere.
// - skin_diffuse returns reflected diffuse radiance without albedo; the caller multiplies by
//   albedo (pre-scatter texturing, as in Jimenez et al.'s separable SSS demo).

#ifndef DERMIS_COMMON_SURFACE
#define DERMIS_COMMON_SURFACE

// The skin material's uniforms (u_roughness, u_specular, u_subsurface_color, u_normal_blur, ...),
// generated from dermis.shaders.material.MATERIAL_PARAMETERS by the Python loader.
#include MATERIAL_UNIFORMS

const float PI = 3.14159265358979;

struct SkinSurface {
    vec3 position;         // world position, mm
    vec3 normal;           // shading normal with normal map / bump detail, unit length
    vec3 normal_blurred;   // smooth interpolated vertex normal, unit length
    vec3 view;             // unit vector from the surface towards the eye
    vec3 albedo;           // diffuse albedo, linear
    float curvature;       // 1/mm, >= 0
    float roughness;       // Beckmann slope RMS m of the specular lobe
    float specular;        // specular intensity rho_s
};

struct SkinLight {
    vec3 direction;        // unit vector from the surface towards the light
    vec3 radiance;         // see header
    float shadow;          // visibility, 1 = lit
    vec3 diffuse_shadow;   // per-channel shadow of diffuse light, see header
};

float saturate(float x) { return clamp(x, 0.0, 1.0); }
vec3 saturate(vec3 x) { return clamp(x, vec3(0.0), vec3(1.0)); }

#endif
