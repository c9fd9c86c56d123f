// gbuffer.frag: fills the G-buffer of the deferred skin pipeline.
//
// Targets (all RGBA32F, linear):
//   0 albedo.rgb (linear; emission radiance for emitters), a = material class (DERMIS_CLASS_BACKGROUND,
//     DERMIS_CLASS_SKIN with SSS, DERMIS_CLASS_EMITTER, DERMIS_CLASS_OPAQUE without SSS: dermis.shaders.codes)
//   1 detail normal xyz (world, unit), w = curvature (1/mm)
//   2 world position xyz (mm), w = linear view depth (mm, along the camera axis)
//   3 blurred (interpolated vertex) normal xyz, w = specular map (times the material's specular; 1 without)
// Options: CURVATURE_FROM_DERIVATIVES 1 takes Penner's screen-space estimate
// length(fwidth(N)) / length(fwidth(P)) (constant per triangle on a faceted mesh), 0 the
// smoothed per-vertex curvature (Penner & Borshukov 2011; NVIDIA FaceWorks).
// Normal maps are tangent space, applied with a cotangent frame from screen derivatives, so no
// tangents are stored (Schueler 2013, "Followup: normal mapping without precomputed tangents").

#ifndef CURVATURE_FROM_DERIVATIVES
#define CURVATURE_FROM_DERIVATIVES 0
#endif

#include "common_surface.glsl"

uniform vec3 u_albedo;            // linear (emission radiance when u_material_class == DERMIS_CLASS_EMITTER)
uniform int u_material_class;
uniform int u_has_albedo_map;
uniform sampler2D u_albedo_map;   // rgb: linear albedo (decoded from sRGB on load), a: specular map
uniform int u_has_normal_map;
uniform sampler2D u_normal_map;   // tangent space, xyz in [0, 1]
uniform vec3 u_camera_position;
uniform vec3 u_camera_forward;

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in float v_curvature;

layout(location = 0) out vec4 o_albedo;
layout(location = 1) out vec4 o_normal;
layout(location = 2) out vec4 o_position;
layout(location = 3) out vec4 o_blurred;

vec3 apply_normal_map(vec3 n, vec3 p, vec2 uv) {
    vec3 dp1 = dFdx(p);
    vec3 dp2 = dFdy(p);
    vec2 duv1 = dFdx(uv);
    vec2 duv2 = dFdy(uv);
    vec3 dp2perp = cross(dp2, n);
    vec3 dp1perp = cross(n, dp1);
    vec3 t = dp2perp * duv1.x + dp1perp * duv2.x;
    vec3 b = dp2perp * duv1.y + dp1perp * duv2.y;
    float inv_max = inversesqrt(max(max(dot(t, t), dot(b, b)), 1e-20));
    vec3 m = texture(u_normal_map, uv).xyz * 2.0 - 1.0;
    return normalize(t * inv_max * m.x + b * inv_max * m.y + n * m.z);
}

// Procedural pores: height h = a sin(f x) sin(f y) sin(f z); the detail normal tilts against the
// tangential part of grad h.
vec3 apply_bump(vec3 n, vec3 p) {
    vec3 s = sin(u_bump_frequency * p);
    vec3 c = cos(u_bump_frequency * p);
    vec3 grad = u_bump_amplitude * u_bump_frequency * vec3(c.x * s.y * s.z, s.x * c.y * s.z, s.x * s.y * c.z);
    return normalize(n - (grad - dot(grad, n) * n));
}

void main() {
    vec3 blurred = normalize(v_normal);
    if (!gl_FrontFacing) {
        blurred = -blurred;
    }
    vec3 detail = blurred;
    if (u_has_normal_map != 0) {
        detail = apply_normal_map(detail, v_world, v_uv);
    }
    if (u_bump_amplitude > 0.0) {
        detail = apply_bump(detail, v_world);
    }
#if CURVATURE_FROM_DERIVATIVES
    float curvature = length(fwidth(blurred)) / max(length(fwidth(v_world)), 1e-12);
#else
    float curvature = v_curvature;
#endif
    vec3 albedo = u_albedo;
    float specular_scale = 1.0;
    if (u_has_albedo_map != 0) {
        vec4 surface = texture(u_albedo_map, v_uv);
        albedo *= surface.rgb;
        specular_scale = surface.a;
    }
    o_albedo = vec4(albedo, float(u_material_class));
    o_normal = vec4(detail, curvature);
    o_position = vec4(v_world, dot(v_world - u_camera_position, u_camera_forward));
    o_blurred = vec4(blurred, specular_scale);
}
