// common_translucency.glsl: light transmitted through thin skin (ears, nostrils), from the
// shadow map.
//
// Provides: vec3 skin_transmittance(float thickness_mm),
//           vec3 skin_translucency(SkinSurface s, SkinLight l),
//           vec3 skin_translucency(SkinSurface s, SkinLight l, float light_path_mm).
// The two-argument form measures the thickness in dermis's shadow map (steps 1-2 below); an engine
// with its own shadow maps passes the light's path inside the object, in mm, to the three-argument
// form (the HLSL port's only form).
// Recipe (Jimenez, Whelan, Sundstedt & Gutierrez 2010, "Real-time realistic skin translucency",
// IEEE CG&A 30(4), and SSSSTransmittance in SeparableSSS.h):
//   1. shrink the position along the geometric normal (u_translucency_shrink mm) so the surface
//      does not read its own depth;
//   2. thickness d = u_translucency_scale * max(|P' - light| - dermis_shadow_map_distance(P'), 0), mm
//      (linear distances, see common_shadow.glsl; scale 1 = physical thickness);
//   3. T(d) from the profile's transmittance, baked by Python into u_transmittance_lut
//      (RGB, linear): texel i at d = u_transmittance_max (i + 0.5) / width, read at
//      u = d / u_transmittance_max, the layout of dermis.bake.transmittance, of the kit's
//      transmittance.* files and of the renderer's table (dermis.render.tables); the kit's
//      README gives the value of u_transmittance_max for its table;
//   4. result = T(d) * dermis_saturate(dot(L, -N)) * radiance; added to the diffuse light and not
//      multiplied by the shadow term (the light arrives from behind, through the occluder).
//      Jimenez et al. wrap the cosine, saturate(0.3 + dot(L, -N)); dermis does not: its diffuse
//      terms (the pre-integrated LUT, the screen-space blur) already carry light past the
//      terminator, and the wrap lit the lit side's terminator band again with T(d ~ 0), where the
//      shadow map's thickness follows the mesh's facets (a staircase of orange blocks on a head).
// Light: SkinLight.radiance = E / pi, the Lambert BRDF's 1/pi folded into the light (engine
// conversions in common_surface.glsl's header).
// The caller multiplies by albedo, like every other diffuse term.

#ifndef DERMIS_COMMON_TRANSLUCENCY
#define DERMIS_COMMON_TRANSLUCENCY

#include "common_surface.glsl"
#include "common_shadow.glsl"

uniform sampler2D u_transmittance_lut;   // width x 1, RGB = T(d), linear filtering
uniform float u_transmittance_max;       // mm, the table's far edge (u = 1), half a texel past the last centre
uniform float u_translucency_scale;      // dimensionless, 1 = physical thickness
uniform float u_translucency_shrink;     // mm

vec3 skin_transmittance(float thickness_mm) {
    return texture(u_transmittance_lut, vec2(clamp(thickness_mm / u_transmittance_max, 0.0, 1.0), 0.5)).rgb;
}

// The engine's own thickness: light_path_mm is the distance the light travels inside the object
// to reach the shrunk position (as the HLSL port's skin_translucency takes it).
vec3 skin_translucency(SkinSurface s, SkinLight l, float light_path_mm) {
    float thickness = u_translucency_scale * max(light_path_mm, 0.0);
    return skin_transmittance(thickness) * dermis_saturate(dot(l.direction, -s.normal_blurred)) * l.radiance;
}

// The thickness from dermis's linear-distance shadow map (common_shadow.glsl).
vec3 skin_translucency(SkinSurface s, SkinLight l) {
    vec3 shrunk = s.position - s.normal_blurred * u_translucency_shrink;
    return skin_translucency(s, l, dermis_light_distance(shrunk) - dermis_shadow_map_distance(shrunk));
}

#endif
