// surface_lambert.hlsl: HLSL port of surface_lambert.glsl, the Lambertian baseline.
// skin_diffuse = saturate(N.L) * radiance * shadow. Source: Lambert (1760), Photometria.

#include "common_surface.hlsl"

float3 skin_diffuse(SkinSurface s, SkinLight l) {
    return saturate(dot(s.normal, l.direction)) * l.radiance * l.shadow;
}
