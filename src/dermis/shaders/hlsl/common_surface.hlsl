// common_surface.hlsl: HLSL port of common_surface.glsl (UE, Unity and other HLSL engines).
//
// Provides: struct SkinSurface, struct SkinLight, PI. Every surface_*.hlsl implements
//     float3 skin_diffuse(SkinSurface s, SkinLight l);
// Conventions as in the GLSL library: linear colour before tone mapping, mm, curvature in 1/mm,
// SkinLight.radiance scaled so a white Lambertian facing the light reflects it (pi folded in),
// skin_diffuse returns light without albedo. Material parameters are globals of $Globals
// (generated from dermis.shaders.material); textures are globals too, sampled with
// DermisLinearClamp (bilinear, clamp to edge).

#ifndef DERMIS_COMMON_SURFACE
#define DERMIS_COMMON_SURFACE

#include MATERIAL_UNIFORMS

static const float PI = 3.14159265358979;

SamplerState DermisLinearClamp;

struct SkinSurface {
    float3 position;        // world position, mm
    float3 normal;          // detail shading normal, unit
    float3 normal_blurred;  // smooth vertex normal, unit
    float3 view;            // towards the eye, unit
    float3 albedo;          // linear
    float curvature;        // 1/mm
    float roughness;        // Beckmann m
    float specular;         // rho_s
};

struct SkinLight {
    float3 direction;       // towards the light, unit
    float3 radiance;        // see header
    float shadow;           // visibility, 1 = lit
    float3 diffuse_shadow;  // per-channel shadow of diffuse light (Penner's penumbra), else shadow
};

#endif
