// common_screen_space.glsl: view-space positions from linear depth, for the screen-space SSS passes.
//
// Provides: vec3 view_position(vec2 uv, float depth), vec2 uv_per_mm(float depth),
//           float mm_per_pixel(float depth), bool is_skin(vec2 uv), float linear_depth(vec2 uv).
// Inputs: u_gbuffer_albedo (a = material class), u_gbuffer_position (w = linear depth along the
// camera axis, mm), the camera's vertical field of view and aspect ratio. A point at texture
// coordinate uv and linear depth z lies at view-space
//   P = ((2 u - 1) aspect tan(fovy / 2) z, (2 v - 1) tan(fovy / 2) z, -z)   (mm),
// the inverse of the symmetric perspective projection the renderer uses; only depth is read, so a
// pass works from any depth buffer. One mm in the plane at depth z spans
// 1 / (2 z tan(fovy / 2)) in v and that over aspect in u.

#ifndef DERMIS_COMMON_SCREEN_SPACE
#define DERMIS_COMMON_SCREEN_SPACE

#include RENDER_CODES

uniform sampler2D u_gbuffer_albedo;   // a = material class
uniform sampler2D u_gbuffer_position; // w = linear depth, mm (nearest filtering)
uniform float u_tan_half_fovy;
uniform float u_aspect;               // width / height

bool is_skin(vec2 uv) {
    return abs(texture(u_gbuffer_albedo, uv).a - float(CLASS_SKIN)) < 0.5;
}

float linear_depth(vec2 uv) {
    return texture(u_gbuffer_position, uv).w;
}

vec3 view_position(vec2 uv, float depth) {
    vec2 ndc = uv * 2.0 - 1.0;
    return vec3(ndc.x * u_aspect * u_tan_half_fovy * depth, ndc.y * u_tan_half_fovy * depth, -depth);
}

vec2 uv_per_mm(float depth) {
    return vec2(1.0 / u_aspect, 1.0) / (2.0 * depth * u_tan_half_fovy);
}

float mm_per_pixel(float depth) {
    return 2.0 * depth * u_tan_half_fovy / float(textureSize(u_gbuffer_position, 0).y);
}

#endif
