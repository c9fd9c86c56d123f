// common_translucency.hlsl: HLSL port of common_translucency.glsl (Jimenez et al. 2010,
// "Real-time realistic skin translucency"). The engine supplies the thickness: the distance the
// light travels inside the object, |P' - light| - shadow-map distance at P' (P' shrunk by
// u_translucency_shrink mm along the normal), in mm, from a shadow map that stores linear
// distance. T(d) comes from u_transmittance_lut (width x 1, RGB), baked from the profile by
// dermis: texel i at d = u_transmittance_max (i + 0.5) / width, read at u = d / u_transmittance_max
// (dermis.bake.transmittance, the kit's transmittance.* files and the renderer's table); the kit's
// README gives the value of u_transmittance_max for its table.
// result = T(d) * saturate(dot(L, -N)) * radiance, added to diffuse, not shadowed (no wrap: see
// common_translucency.glsl).
// Light: SkinLight.radiance = E / pi, the Lambert BRDF's 1/pi folded into the light (engine
// conversions in common_surface.hlsl's header).

#include "common_surface.hlsl"

Texture2D<float4> u_transmittance_lut;
float u_transmittance_max;      // mm, the table's far edge (u = 1), half a texel past the last centre
float u_translucency_scale;     // 1 = physical thickness
float u_translucency_shrink;    // mm

float3 skin_transmittance(float thickness_mm) {
    float u = saturate(thickness_mm / u_transmittance_max);
    return u_transmittance_lut.SampleLevel(DermisLinearClamp, float2(u, 0.5), 0.0).rgb;
}

float3 skin_translucency(SkinSurface s, SkinLight l, float light_path_mm) {
    float thickness = u_translucency_scale * max(light_path_mm, 0.0);
    return skin_transmittance(thickness) * saturate(dot(l.direction, -s.normal_blurred)) * l.radiance;
}
