// common_shadow.glsl: shadow maps that store linear light distance, for visibility and thickness.
//
// Provides: float light_distance(vec3 p), float shadow_map_distance(vec3 p),
//           float shadow_visibility(vec3 p, vec3 n, vec3 l, float bias).
// The shadow pass (shadow.frag) writes, per texel, the linear distance from the light to the
// nearest surface, in mm: the distance along the light's axis for a directional light
// (orthographic map), the Euclidean distance |P - light| for spot lights (perspective map) and
// point lights. A point light's cube shadow map is stored as six square faces side by side
// (+X, -X, +Y, -Y, +Z, -Z, OpenGL cube-map order) in one 2-D texture, which keeps one sampler type
// for every light and works the same in WebGL 2. Linear distances make the translucency
// thickness |d_receiver - d_map| a length in mm for every light type (Jimenez et al. 2010).
// Visibility: 3x3 percentage-closer filtering (Reeves et al. 1987), kept inside a cube face, with
// a normal offset of one texel and a slope-scaled bias (1.5 texels x tan of the light's incidence
// angle: the PCF taps reach one texel out, quantisation half a texel) against self-shadowing.

#ifndef DERMIS_COMMON_SHADOW
#define DERMIS_COMMON_SHADOW

// LIGHT_DIRECTIONAL, LIGHT_SPOT, LIGHT_POINT: u_light_type codes, generated from dermis.render.codes.
#include RENDER_CODES

uniform int u_light_type;
uniform vec3 u_light_position;     // mm (spot, point); a point on the map's near plane (directional)
uniform vec3 u_light_axis;         // unit vector the light points along (directional, spot)
uniform mat4 u_light_matrix[6];    // world -> clip of the map; six cube faces for a point light
uniform sampler2D u_shadow_map;    // R = linear light distance, mm; nearest filtering
uniform vec2 u_shadow_texel;       // 1 / texture size in texels
uniform float u_shadow_texel_size; // mm per texel (directional) or mm per texel per mm of distance

float light_distance(vec3 p) {
    if (u_light_type == LIGHT_DIRECTIONAL) {
        return dot(p - u_light_position, u_light_axis);
    }
    return length(p - u_light_position);
}

int cube_face(vec3 d) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        return d.x > 0.0 ? 0 : 1;
    }
    if (a.y >= a.z) {
        return d.y > 0.0 ? 2 : 3;
    }
    return d.z > 0.0 ? 4 : 5;
}

// Shadow-map coordinates of p: xy in [0, 1] of the whole texture, z = face (0 for 2-D maps),
// w = 0 when p projects outside the map.
vec4 shadow_coordinates(vec3 p) {
    int face = u_light_type == LIGHT_POINT ? cube_face(p - u_light_position) : 0;
    vec4 clip = u_light_matrix[face] * vec4(p, 1.0);
    vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
    float inside = (clip.w > 0.0 && all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0)))) ? 1.0 : 0.0;
    return vec4(uv, float(face), inside);
}

vec2 shadow_texture_uv(vec2 face_uv, float face) {
    if (u_light_type == LIGHT_POINT) {
        return vec2((face + face_uv.x) / 6.0, face_uv.y);
    }
    return face_uv;
}

// Bilinear interpolation of the stored distance over the texels that saw a surface (texels still
// holding the clear value, >= 1e29, are left out and the weights renormalised), done by hand with
// texelFetch: smooth thickness on curved and oblique surfaces, no bright fringe at the map's
// silhouettes, and no need for filterable float textures (WebGL 2).
float shadow_map_distance(vec3 p) {
    vec4 c = shadow_coordinates(p);
    if (c.w == 0.0) {
        return light_distance(p);
    }
    vec2 face_texel = u_light_type == LIGHT_POINT ? u_shadow_texel * vec2(6.0, 1.0) : u_shadow_texel;
    vec2 face_size = 1.0 / face_texel;
    vec2 texel = c.xy * face_size - 0.5;
    vec2 base = floor(texel);
    vec2 f = texel - base;
    float sum = 0.0;
    float weight = 0.0;
    for (int y = 0; y <= 1; ++y) {
        for (int x = 0; x <= 1; ++x) {
            vec2 face_xy = clamp(base + vec2(float(x), float(y)), vec2(0.0), face_size - 1.0);
            ivec2 xy = ivec2(face_xy) + ivec2(u_light_type == LIGHT_POINT ? int(c.z) * int(face_size.x) : 0, 0);
            float d = texelFetch(u_shadow_map, xy, 0).r;
            float w = (x == 1 ? f.x : 1.0 - f.x) * (y == 1 ? f.y : 1.0 - f.y);
            if (d < 1e29) {
                sum += w * d;
                weight += w;
            }
        }
    }
    return weight > 0.0 ? sum / weight : light_distance(p);
}

// World size (mm) of one shadow-map texel at p.
float shadow_footprint(vec3 p) {
    return u_light_type == LIGHT_DIRECTIONAL ? u_shadow_texel_size : light_distance(p) * u_shadow_texel_size;
}

// n: geometric normal, l: unit vector towards the light, bias: constant bias in mm.
float shadow_visibility(vec3 p, vec3 n, vec3 l, float bias) {
    float footprint = shadow_footprint(p);
    float cos_incidence = clamp(dot(n, l), 0.05, 1.0);
    float tan_incidence = sqrt(1.0 - cos_incidence * cos_incidence) / cos_incidence;
    vec3 q = p + n * footprint;
    vec4 c = shadow_coordinates(q);
    if (c.w == 0.0) {
        return 1.0;
    }
    float receiver = light_distance(q) - bias - 1.5 * footprint * tan_incidence;
    vec2 face_texel = u_light_type == LIGHT_POINT ? u_shadow_texel * vec2(6.0, 1.0) : u_shadow_texel;
    float lit = 0.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            vec2 face_uv = clamp(c.xy + vec2(float(x), float(y)) * face_texel, 0.5 * face_texel, 1.0 - 0.5 * face_texel);
            lit += receiver <= texture(u_shadow_map, shadow_texture_uv(face_uv, c.z)).r ? 1.0 : 0.0;
        }
    }
    return lit / 9.0;
}

#endif
